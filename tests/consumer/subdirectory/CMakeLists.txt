cmake_minimum_required(VERSION 3.24)
project(consumer_subdirectory LANGUAGES CXX)

# EXCLUDE_FROM_ALL: only the modules the consumer links are built.
add_subdirectory("${SENSORIMOTOR_SOURCE_DIR}" sensorimotor EXCLUDE_FROM_ALL)
# As a subproject, only the library is configured.
foreach(option TESTS BENCHMARKS EXAMPLES DOCS INSTALL)
  if(SENSORIMOTOR_BUILD_${option} OR SENSORIMOTOR_${option})
    message(FATAL_ERROR "SENSORIMOTOR_(BUILD_)${option} must default to OFF in a subproject")
  endif()
endforeach()
if(TARGET sensorimotor_core_tests OR TARGET sensorimotor_bench OR TARGET sensorimotor_testbed)
  message(FATAL_ERROR "a subproject must not get the tests, benchmarks or testbed")
endif()

if(NOT TARGET sensorimotor::sensorimotor OR NOT TARGET sensorimotor::body)
  message(FATAL_ERROR "the umbrella and module targets must exist")
endif()

add_executable(consumer_subdirectory ../find_package/main.cpp)
target_link_libraries(consumer_subdirectory PRIVATE sensorimotor::core sensorimotor::robot sensorimotor::saliency)
