# Consumer tests: the library used the two ways a project uses it.
#   consumer.install              installs this build into a fresh temporary prefix
#   consumer.find_package         builds and runs a project using find_package(... COMPONENTS core robot)
#   consumer.unknown_component    find_package with a component that does not exist fails clearly
#   consumer.wrong_major_version  find_package(sensorimotor 1.0) is refused (SameMajorVersion)
#   consumer.pkg_config           compiles and runs a program with `pkg-config --cflags --libs sensorimotor`
#   consumer.add_subdirectory     builds and runs a project that add_subdirectory()s the source tree
#   consumer.colcon               builds the source tree as colcon does (package.xml, shared libraries,
#                                 install prefix), then a find_package project against it
set(prefix "${CMAKE_CURRENT_BINARY_DIR}/prefix")
set(work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(src "${CMAKE_CURRENT_SOURCE_DIR}")

# The build of the consumers uses this build's compiler and flags (so an ASan build links).
set(consumer_options
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
    "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}")
set(generator_options
    --build-generator "${CMAKE_GENERATOR}"
    --build-makeprogram "${CMAKE_MAKE_PROGRAM}"
    --build-noclean)

add_test(NAME consumer.install
         COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${prefix} -DWORK=${work}
                 -P "${src}/install.cmake")
set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP sensorimotor_installed LABELS consumer)

add_test(NAME consumer.find_package
         COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${src}/find_package" "${work}/find_package" ${generator_options}
                 --build-options "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_options}
                 --test-command consumer_find_package)

add_test(NAME consumer.unknown_component
         COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${src}/request" "${work}/unknown_component" ${generator_options}
                 --build-options "-DCMAKE_PREFIX_PATH=${prefix}" "-DREQUEST_VERSION=0.1"
                 "-DREQUEST_COMPONENTS=core;nosuchmodule" ${consumer_options})
set_tests_properties(consumer.unknown_component PROPERTIES
  PASS_REGULAR_EXPRESSION "sensorimotor: unknown component\\(s\\) nosuchmodule; the components are the modules: core, robot")

add_test(NAME consumer.wrong_major_version
         COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${src}/request" "${work}/wrong_major_version" ${generator_options}
                 --build-options "-DCMAKE_PREFIX_PATH=${prefix}" "-DREQUEST_VERSION=1.0"
                 "-DREQUEST_COMPONENTS=core" ${consumer_options})
set_tests_properties(consumer.wrong_major_version PROPERTIES
  PASS_REGULAR_EXPRESSION "sensorimotorConfig.cmake, version: ${PROJECT_VERSION}")

set_tests_properties(consumer.find_package consumer.unknown_component consumer.wrong_major_version
                     PROPERTIES FIXTURES_REQUIRED sensorimotor_installed LABELS consumer)

find_program(SENSORIMOTOR_PKG_CONFIG NAMES pkg-config pkgconf)
if(SENSORIMOTOR_PKG_CONFIG)
  add_test(NAME consumer.pkg_config
           COMMAND "${CMAKE_COMMAND}" -DPKG_CONFIG=${SENSORIMOTOR_PKG_CONFIG} -DPREFIX=${prefix}
                   -DCXX=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                   "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -DSOURCE=${src}/find_package/main.cpp
                   -DWORK=${work}/pkg_config -P "${src}/pkg_config.cmake")
  set_tests_properties(consumer.pkg_config PROPERTIES FIXTURES_REQUIRED sensorimotor_installed LABELS consumer)
endif()

add_test(NAME consumer.add_subdirectory
         COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${src}/subdirectory" "${work}/subdirectory" ${generator_options}
                 --build-options "-DSENSORIMOTOR_SOURCE_DIR=${PROJECT_SOURCE_DIR}" ${consumer_options}
                 --test-command consumer_subdirectory)
# Also after consumer.install, which clears every consumer's build folder first.
set_tests_properties(consumer.add_subdirectory PROPERTIES FIXTURES_REQUIRED sensorimotor_installed LABELS consumer)

add_test(NAME consumer.colcon
         COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${work}/colcon -DVERSION=${PROJECT_VERSION}
                 "-DGENERATOR=${CMAKE_GENERATOR}" "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}" "-DCXX=${CMAKE_CXX_COMPILER}"
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}" -P "${src}/colcon.cmake")
# After consumer.install, which clears every consumer's folder first. Label colcon: the asan
# test preset leaves it out (a third build of the whole library, 4 min under ASan, to run a
# find_package consumer that the release preset already runs on the same sources).
set_tests_properties(consumer.colcon PROPERTIES FIXTURES_REQUIRED sensorimotor_installed LABELS "consumer;colcon")
