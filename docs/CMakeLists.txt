# `docs` target: the Doxygen HTML reference (build/<preset>/docs/html), when doxygen exists.
find_package(Doxygen)
if(NOT DOXYGEN_FOUND)
  message(STATUS "sensorimotor: doxygen not found, no 'docs' target (./scripts/dev docs installs it)")
  return()
endif()
set(SENSORIMOTOR_DOCS_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}")
configure_file(Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)
add_custom_target(docs
  COMMAND "${DOXYGEN_EXECUTABLE}" "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
  COMMENT "Doxygen: ${CMAKE_CURRENT_BINARY_DIR}/html/index.html"
  VERBATIM)
