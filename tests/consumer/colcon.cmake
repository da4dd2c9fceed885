# The repository built the way colcon builds a package whose package.xml says build_type cmake:
# configure the source tree with CMAKE_INSTALL_PREFIX=<install>/<package>, build, install; then
# a project finds it with find_package through CMAKE_PREFIX_PATH and runs (ctest consumer.colcon).
# Shared libraries, as ROS 2 builds them, so the installed sonames and the run-time SIMD
# dispatch of libsensorimotor_saliency are exercised.
#
# Usage: cmake -DSOURCE_DIR= -DWORK= -DVERSION= -DGENERATOR= -DMAKE_PROGRAM= -DCXX= "-DCXX_FLAGS="
#              "-DLINK_FLAGS=" -DBUILD_TYPE= -P colcon.cmake
file(READ "${SOURCE_DIR}/package.xml" manifest)
foreach(pattern IN ITEMS "<package format=\"3\">" "<name>sensorimotor</name>" "<version>${VERSION}</version>"
                         "<build_type>cmake</build_type>" "<depend>eigen</depend>" "<depend>libopencv-dev</depend>")
  string(FIND "${manifest}" "${pattern}" at)
  if(at LESS 0)
    message(FATAL_ERROR "package.xml lacks ${pattern}")
  endif()
endforeach()

set(build "${WORK}/build/sensorimotor")
set(install "${WORK}/install/sensorimotor")
file(REMOVE_RECURSE "${WORK}")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

# colcon's cmake step, plus the --cmake-args a user gives to build just the library.
run("configure" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${build}" -G "${GENERATOR}" "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}"
    "-DCMAKE_INSTALL_PREFIX=${install}" -DBUILD_TESTING=OFF -DSENSORIMOTOR_BUILD_EXAMPLES=OFF
    -DSENSORIMOTOR_BUILD_DOCS=OFF -DBUILD_SHARED_LIBS=ON "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
    "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
    "-DCMAKE_SHARED_LINKER_FLAGS=${LINK_FLAGS}")
if(EXISTS "${build}/tests" OR EXISTS "${build}/benchmarks")
  message(FATAL_ERROR "BUILD_TESTING=OFF must leave out the tests and benchmarks")
endif()
run("build" "${CMAKE_COMMAND}" --build "${build}")
run("install" "${CMAKE_COMMAND}" --install "${build}")

string(REGEX MATCH "^[0-9]+\\.[0-9]+" major_minor "${VERSION}")
foreach(file IN ITEMS "lib/libsensorimotor_saliency.so.${VERSION}" "lib/libsensorimotor_saliency.so.${major_minor}"
                      "share/sensorimotor/package.xml" "share/ament_index/resource_index/packages/sensorimotor")
  file(GLOB found "${install}/${file}" "${install}/lib/*/${file}")
  string(REPLACE "lib/" "lib/*/" multiarch "${file}")
  file(GLOB found_multiarch "${install}/${multiarch}")
  if(NOT found AND NOT found_multiarch)
    message(FATAL_ERROR "not installed: ${file}")
  endif()
endforeach()

run("consumer" "${CMAKE_CTEST_COMMAND}" --build-and-test "${SOURCE_DIR}/tests/consumer/find_package" "${WORK}/consumer"
    --build-generator "${GENERATOR}" --build-makeprogram "${MAKE_PROGRAM}"
    --build-options "-DCMAKE_PREFIX_PATH=${install}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_CXX_COMPILER=${CXX}"
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
    --test-command consumer_find_package)
message(STATUS "${output}")
