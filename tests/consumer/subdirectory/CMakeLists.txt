cmake_minimum_required(VERSION 3.24)
project(consumer_subdirectory LANGUAGES CXX)

add_subdirectory("${SENSORIMOTOR_SOURCE_DIR}" sensorimotor)
# As a subproject, only the library is configured.
foreach(option TESTS BENCHMARKS EXAMPLES DOCS INSTALL)
  if(SENSORIMOTOR_BUILD_${option} OR SENSORIMOTOR_${option})
    message(FATAL_ERROR "SENSORIMOTOR_(BUILD_)${option} must default to OFF in a subproject")
  endif()
endforeach()
if(TARGET sensorimotor_core_tests OR TARGET sensorimotor_bench OR TARGET sensorimotor_testbed)
  message(FATAL_ERROR "a subproject must not get the tests, benchmarks or testbed")
endif()

add_executable(consumer_subdirectory ../find_package/main.cpp)
target_link_libraries(consumer_subdirectory PRIVATE sensorimotor::sensorimotor)
