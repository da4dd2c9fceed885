cmake_minimum_required(VERSION 3.24)

project(
  sensorimotor
  VERSION 0.1.0
  DESCRIPTION "Developmental sensorimotor algorithms for robots: motion saliency, log-polar blobs, visuomotor memory, servoing, EM segmentation, naive-Bayes saliency, egomotion, topological navigation"
  HOMEPAGE_URL "https://github.com/sensorimotor/sensorimotor"
  LANGUAGES CXX)

# Options exist only for the top-level project: a consumer using add_subdirectory gets
# just the library targets.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(SENSORIMOTOR_IS_TOP_LEVEL ON)
else()
  set(SENSORIMOTOR_IS_TOP_LEVEL OFF)
endif()

# BUILD_TESTING=OFF (CTest's and colcon's convention) also turns the tests and benchmarks off
# by default: they are the parts that need GoogleTest and Google Benchmark.
set(SENSORIMOTOR_TESTING_DEFAULT ${SENSORIMOTOR_IS_TOP_LEVEL})
if(DEFINED BUILD_TESTING AND NOT BUILD_TESTING)
  set(SENSORIMOTOR_TESTING_DEFAULT OFF)
endif()
option(SENSORIMOTOR_BUILD_TESTS "Build the gtest suite and the consumer tests" ${SENSORIMOTOR_TESTING_DEFAULT})
option(SENSORIMOTOR_BUILD_BENCHMARKS "Build the Google Benchmark binary sensorimotor_bench" ${SENSORIMOTOR_TESTING_DEFAULT})
option(SENSORIMOTOR_BUILD_EXAMPLES "Build the example programs and the testbed" ${SENSORIMOTOR_IS_TOP_LEVEL})
option(SENSORIMOTOR_BUILD_DOCS "Add the 'docs' target (needs doxygen)" ${SENSORIMOTOR_IS_TOP_LEVEL})
option(SENSORIMOTOR_INSTALL "Generate the install and export rules" ${SENSORIMOTOR_IS_TOP_LEVEL})
# Off unless asked for (the fuzz preset): the libFuzzer targets need clang and its fuzzer runtime.
option(SENSORIMOTOR_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(sensorimotorDependencies)
include(sensorimotorModule)

# The umbrella target: links every module.
add_library(sensorimotor INTERFACE)
add_library(sensorimotor::sensorimotor ALIAS sensorimotor)
target_compile_features(sensorimotor INTERFACE cxx_std_17)

# One line per module: name, compiled sources (none = header-only), modules it uses.
sensorimotor_add_module(core SOURCES src/core/image.cpp src/core/storage.cpp)
sensorimotor_add_module(robot DEPENDS core)
sensorimotor_add_module(saliency SOURCES src/saliency/motion_saliency.cpp src/saliency/motion_kernel.cpp src/saliency/motion_kernel_baseline.cpp src/saliency/motion_kernel_avx2.cpp src/saliency/motion_kernel_avx512.cpp DEPENDS core)
sensorimotor_add_module(logpolar SOURCES src/logpolar/log_polar_segmenter.cpp src/logpolar/split_kernel.cpp src/logpolar/split_kernel_baseline.cpp src/logpolar/split_kernel_avx2.cpp src/logpolar/split_kernel_avx512.cpp src/logpolar/sample_kernel_avx2.cpp DEPENDS core)
sensorimotor_add_module(correlation DEPENDS core)
sensorimotor_add_module(memory SOURCES src/memory/visuomotor_memory.cpp DEPENDS core)
sensorimotor_add_module(motor DEPENDS core)
sensorimotor_add_module(servo DEPENDS core)
sensorimotor_add_module(segmentation SOURCES src/segmentation/background_model.cpp src/segmentation/color_gmm.cpp src/segmentation/snapshot_segmenter.cpp
                        src/segmentation/pixel_kernels.cpp src/segmentation/pixel_kernels_baseline.cpp src/segmentation/pixel_kernels_avx2.cpp
                        src/segmentation/pixel_kernels_avx512.cpp DEPENDS core)
sensorimotor_add_module(observe SOURCES src/observe/object_observer.cpp DEPENDS core robot segmentation servo)
sensorimotor_add_module(bayes SOURCES src/bayes/persistence.cpp DEPENDS core)
sensorimotor_add_module(egomotion DEPENDS core)
sensorimotor_add_module(vocabulary DEPENDS core)
sensorimotor_add_module(topomap SOURCES src/topomap/topological_map.cpp DEPENDS core)

# Loops: compose modules and talk to the robot only through the robot interfaces.
sensorimotor_add_module(body SOURCES src/body/body_definition.cpp src/body/motor_pattern.cpp src/body/body_explorer.cpp
                        src/body/view_shift_estimator.cpp
                        DEPENDS core robot saliency logpolar correlation memory motor)
sensorimotor_add_module(approach SOURCES src/approach/colour_blobs.cpp src/approach/approach_loop.cpp DEPENDS core robot bayes)
sensorimotor_add_module(navigate SOURCES src/navigate/mapper.cpp src/navigate/navigator.cpp
                        DEPENDS core robot egomotion vocabulary topomap)

# The testbed (synthetic robot and worlds) serves tests, examples and benchmarks.
if(SENSORIMOTOR_BUILD_EXAMPLES OR SENSORIMOTOR_BUILD_TESTS OR SENSORIMOTOR_BUILD_BENCHMARKS)
  add_subdirectory(examples/testbed)
endif()

if(SENSORIMOTOR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SENSORIMOTOR_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(SENSORIMOTOR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SENSORIMOTOR_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(SENSORIMOTOR_BUILD_DOCS)
  add_subdirectory(docs)
endif()

if(SENSORIMOTOR_INSTALL)
  include(sensorimotorInstall)
endif()
