# One Google Benchmark binary for every module: benchmarks/*_bench.cpp.
find_package(benchmark REQUIRED)

file(GLOB SENSORIMOTOR_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
add_executable(sensorimotor_bench main.cpp ${SENSORIMOTOR_BENCH_SOURCES})
target_link_libraries(sensorimotor_bench PRIVATE sensorimotor::sensorimotor sensorimotor::testbed benchmark::benchmark)
target_compile_options(sensorimotor_bench PRIVATE ${SENSORIMOTOR_WARNINGS})
# The segmentation peer (cv::BackgroundSubtractorMOG2) lives in video.
target_link_libraries(sensorimotor_bench PRIVATE opencv_video)
# The egomotion peer (cv::findEssentialMat + cv::recoverPose) lives in calib3d.
target_link_libraries(sensorimotor_bench PRIVATE opencv_calib3d)

# The real-footage benchmarks (BM_*/vtest) decode examples/data/vtest.avi with videoio; without
# it they are not registered.
if(TARGET opencv_videoio)
  target_link_libraries(sensorimotor_bench PRIVATE opencv_videoio)
  target_compile_definitions(sensorimotor_bench PRIVATE SENSORIMOTOR_BENCH_VIDEOIO=1)
endif()

# Every benchmark checks its own output; this runs each once (no timing claims) so a wrong
# kernel fails the test suite too.
if(SENSORIMOTOR_BUILD_TESTS)
  add_test(NAME bench.outputs_checked
           COMMAND sensorimotor_bench --benchmark_min_time=0 --benchmark_repetitions=1
                   --benchmark_report_aggregates_only=false)
  # --benchmark_format=json on stdout and --benchmark_out=FILE work as Google Benchmark documents.
  add_test(NAME bench.formats
           COMMAND "${CMAKE_COMMAND}" -DBENCH=$<TARGET_FILE:sensorimotor_bench>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/formats -P "${CMAKE_CURRENT_SOURCE_DIR}/check_formats.cmake")
  set_tests_properties(bench.outputs_checked bench.formats PROPERTIES LABELS bench)
endif()
