find_package(GTest REQUIRED)
include(GoogleTest)

# The test binaries of these modules count every operator new (support/allocation_counter.cpp
# replaces it), so their tests can prove that a hot path allocates nothing.
set(SENSORIMOTOR_ALLOCATION_COUNTED saliency logpolar servo memory motor body segmentation bayes egomotion approach)

list(APPEND SENSORIMOTOR_ALLOCATION_COUNTED vocabulary topomap observe navigate)

# sensorimotor_add_tests(<module> [LIBS <target>...]): one gtest binary per test folder,
# tests/<module>/*_test.cpp, linked with sensorimotor::<module>, the testbed and gtest_main.
function(sensorimotor_add_tests module)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "LIBS")
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
  if(module IN_LIST SENSORIMOTOR_ALLOCATION_COUNTED)
    list(APPEND sources "${CMAKE_CURRENT_SOURCE_DIR}/support/allocation_counter.cpp")
  endif()
  if(NOT sources)
    message(FATAL_ERROR "sensorimotor_add_tests(${module}): no tests/${module}/*_test.cpp")
  endif()
  set(target sensorimotor_${module}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
  target_link_libraries(${target} PRIVATE sensorimotor::${module} sensorimotor::testbed ${ARG_LIBS}
                                          GTest::gtest GTest::gtest_main)
  target_compile_options(${target} PRIVATE ${SENSORIMOTOR_WARNINGS})
  target_compile_definitions(${target} PRIVATE SENSORIMOTOR_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${module}." PROPERTIES LABELS ${module})
endfunction()

# Every module's folder tests/<module>/, plus tests/testbed/ (the synthetic robot itself).
get_property(modules GLOBAL PROPERTY SENSORIMOTOR_MODULES)
foreach(module IN LISTS modules)
  if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${module}")
    message(FATAL_ERROR "module '${module}' has no tests/${module}/ folder")
  endif()
  sensorimotor_add_tests(${module})
endforeach()
sensorimotor_add_tests(testbed)

# egomotion's ξ/γ mapping is checked against cv::omnidir (opencv_contrib's ccalib), linked into
# the test only: the library itself needs just core, imgproc and video.
if(TARGET sensorimotor_egomotion_tests AND TARGET opencv_ccalib)
  target_link_libraries(sensorimotor_egomotion_tests PRIVATE opencv_ccalib)
  target_compile_definitions(sensorimotor_egomotion_tests PRIVATE SENSORIMOTOR_HAVE_OMNIDIR=1)
endif()

# The module rule: a module includes only the modules its DEPENDS line names. The second test
# feeds the checker body's line without memory and expects the violation to be reported, so
# the checker is seen to fail.
get_property(module_depends GLOBAL PROPERTY SENSORIMOTOR_MODULE_DEPENDS)
add_test(NAME rules.module_includes
         COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} "-DMODULES=${module_depends}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/rules/module_includes.cmake")
list(TRANSFORM module_depends REPLACE "^body=(.*)memory,?(.*)$" "body=\\1\\2" OUTPUT_VARIABLE without_memory)
add_test(NAME rules.module_includes_detects
         COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} "-DMODULES=${without_memory}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/rules/module_includes.cmake")
set_tests_properties(rules.module_includes_detects PROPERTIES
  PASS_REGULAR_EXPRESSION "body/body_definition.hpp: includes module 'memory', not in DEPENDS of 'body'")
set_tests_properties(rules.module_includes rules.module_includes_detects PROPERTIES LABELS rules)

add_subdirectory(consumer)
