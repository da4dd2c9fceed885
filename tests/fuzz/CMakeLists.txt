# libFuzzer targets, one per public entry point that takes images, vectors or files
# (docs/fuzzing.md). Built by the `fuzz` preset only: clang, the whole library compiled with
# -fsanitize=fuzzer-no-link,address,undefined; only these executables link libFuzzer's main
# (-fsanitize=fuzzer). `./scripts/dev fuzz [target|all] [seconds]` builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SENSORIMOTOR_BUILD_FUZZERS needs clang and libFuzzer (use the fuzz preset)")
endif()

set(SENSORIMOTOR_FUZZERS "")

# sensorimotor_add_fuzzer(<name> SOURCE <file> LIBS <target>... [DEFINITIONS <def>...]):
# the executable fuzz_<name>; its seed corpus is tests/fuzz/corpus/<name>/.
function(sensorimotor_add_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "SOURCE" "LIBS;DEFINITIONS")
  if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
    message(FATAL_ERROR "fuzz target ${name} has no seed corpus tests/fuzz/corpus/${name}/")
  endif()
  add_executable(fuzz_${name} ${ARG_SOURCE})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_compile_definitions(fuzz_${name} PRIVATE ${ARG_DEFINITIONS})
  target_compile_options(fuzz_${name} PRIVATE ${SENSORIMOTOR_WARNINGS} -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set(SENSORIMOTOR_FUZZERS "${SENSORIMOTOR_FUZZERS}${name} $<TARGET_FILE:fuzz_${name}>\n" PARENT_SCOPE)
endfunction()

sensorimotor_add_fuzzer(mean_gray SOURCE mean_gray.cpp LIBS sensorimotor::core)
sensorimotor_add_fuzzer(deep_mat SOURCE deep_mat.cpp LIBS sensorimotor::core)
sensorimotor_add_fuzzer(rotate_gray SOURCE rotate_gray.cpp LIBS sensorimotor::core)
sensorimotor_add_fuzzer(storage_text SOURCE storage_text.cpp LIBS sensorimotor::core)
sensorimotor_add_fuzzer(motion_saliency SOURCE motion_saliency.cpp LIBS sensorimotor::saliency)
sensorimotor_add_fuzzer(log_polar_segmenter SOURCE log_polar_segmenter.cpp LIBS sensorimotor::logpolar)
sensorimotor_add_fuzzer(logpolar_kernels SOURCE logpolar_kernels.cpp LIBS sensorimotor::logpolar)
sensorimotor_add_fuzzer(sliding_pearson SOURCE sliding_pearson.cpp LIBS sensorimotor::correlation)
sensorimotor_add_fuzzer(visuomotor_memory SOURCE visuomotor_memory.cpp LIBS sensorimotor::memory)
# VisuomotorMemory::load on fuzzed files, once per cv::FileStorage format (each its own corpus).
foreach(format IN ITEMS yml json xml)
  sensorimotor_add_fuzzer(memory_load_${format} SOURCE memory_load.cpp LIBS sensorimotor::memory
                          DEFINITIONS SENSORIMOTOR_FUZZ_EXTENSION=".${format}")
endforeach()
sensorimotor_add_fuzzer(pid_controller SOURCE pid_controller.cpp LIBS sensorimotor::motor)
sensorimotor_add_fuzzer(biased_babbling SOURCE biased_babbling.cpp LIBS sensorimotor::motor sensorimotor::memory)
sensorimotor_add_fuzzer(joint_range SOURCE joint_range.cpp LIBS sensorimotor::motor)
sensorimotor_add_fuzzer(servo_geometry SOURCE servo_geometry.cpp LIBS sensorimotor::servo)
sensorimotor_add_fuzzer(task_solver SOURCE task_solver.cpp LIBS sensorimotor::servo)
sensorimotor_add_fuzzer(view_controller SOURCE view_controller.cpp LIBS sensorimotor::servo)
sensorimotor_add_fuzzer(view_shift_estimator SOURCE view_shift_estimator.cpp LIBS sensorimotor::body)
sensorimotor_add_fuzzer(body_definition SOURCE body_definition.cpp LIBS sensorimotor::body)
sensorimotor_add_fuzzer(fast_motion SOURCE fast_motion.cpp LIBS sensorimotor::body)
sensorimotor_add_fuzzer(motor_pattern SOURCE motor_pattern.cpp LIBS sensorimotor::body)
sensorimotor_add_fuzzer(background_model SOURCE background_model.cpp LIBS sensorimotor::segmentation)
sensorimotor_add_fuzzer(color_gmm SOURCE color_gmm.cpp LIBS sensorimotor::segmentation)
sensorimotor_add_fuzzer(snapshot_segmenter SOURCE snapshot_segmenter.cpp LIBS sensorimotor::segmentation)
# BackgroundModel::load and ColorGmm::load on fuzzed files (one source, SENSORIMOTOR_FUZZ_LOADER).
sensorimotor_add_fuzzer(segmentation_load_background SOURCE segmentation_load.cpp LIBS sensorimotor::segmentation
                        DEFINITIONS SENSORIMOTOR_FUZZ_LOADER=1)
sensorimotor_add_fuzzer(segmentation_load_gmm SOURCE segmentation_load.cpp LIBS sensorimotor::segmentation
                        DEFINITIONS SENSORIMOTOR_FUZZ_LOADER=2)
sensorimotor_add_fuzzer(object_observer SOURCE object_observer.cpp LIBS sensorimotor::observe)
sensorimotor_add_fuzzer(egomotion_camera SOURCE egomotion_camera.cpp LIBS sensorimotor::egomotion)
sensorimotor_add_fuzzer(egomotion_estimator SOURCE egomotion_estimator.cpp LIBS sensorimotor::egomotion)
sensorimotor_add_fuzzer(flow_tracker SOURCE flow_tracker.cpp LIBS sensorimotor::egomotion)
sensorimotor_add_fuzzer(vocabulary_learn SOURCE vocabulary_learn.cpp LIBS sensorimotor::vocabulary)
sensorimotor_add_fuzzer(vocabulary_load SOURCE vocabulary_load.cpp LIBS sensorimotor::vocabulary)
sensorimotor_add_fuzzer(topomap_graph SOURCE topomap_graph.cpp LIBS sensorimotor::topomap)
# TopologicalMap::load on fuzzed files, once per cv::FileStorage format (each its own corpus).
foreach(format IN ITEMS yml json xml)
  sensorimotor_add_fuzzer(topomap_load_${format} SOURCE topomap_load.cpp LIBS sensorimotor::topomap
                          DEFINITIONS SENSORIMOTOR_FUZZ_EXTENSION=".${format}")
endforeach()
sensorimotor_add_fuzzer(map_builder SOURCE map_builder.cpp LIBS sensorimotor::topomap)
sensorimotor_add_fuzzer(route_follower SOURCE route_follower.cpp LIBS sensorimotor::topomap)
sensorimotor_add_fuzzer(panoramic_compass SOURCE panoramic_compass.cpp LIBS sensorimotor::topomap)
# The navigate loop: Navigator with a fuzzed camera and a recording base; Mapper with EgomotionSampler.
sensorimotor_add_fuzzer(navigator SOURCE navigator.cpp LIBS sensorimotor::navigate)
sensorimotor_add_fuzzer(mapper SOURCE mapper.cpp LIBS sensorimotor::navigate sensorimotor::vocabulary)
sensorimotor_add_fuzzer(bayes_blob_features SOURCE bayes_blob_features.cpp LIBS sensorimotor::bayes)
sensorimotor_add_fuzzer(bayes_net SOURCE bayes_net.cpp LIBS sensorimotor::bayes)
sensorimotor_add_fuzzer(bayes_load SOURCE bayes_load.cpp LIBS sensorimotor::bayes)
sensorimotor_add_fuzzer(approach_control SOURCE approach_control.cpp LIBS sensorimotor::approach)
sensorimotor_add_fuzzer(approach_perception SOURCE approach_perception.cpp LIBS sensorimotor::approach)

# "<name> <executable>" per line, for scripts/dev fuzz.
file(GENERATE OUTPUT "${PROJECT_BINARY_DIR}/fuzzers.txt" CONTENT "${SENSORIMOTOR_FUZZERS}")
