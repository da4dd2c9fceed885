# Example programs, one folder each (examples/NN_name/main.cpp). Each takes `--out <dir>`
# for the pictures it writes; `./scripts/dev demo` runs them all with --out build/demo.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)

set(SENSORIMOTOR_EXAMPLE_FILES "")
file(GLOB example_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*")
list(SORT example_dirs)
foreach(dir IN LISTS example_dirs)
  if(NOT EXISTS "${dir}/main.cpp")
    continue()
  endif()
  get_filename_component(name "${dir}" NAME)
  file(GLOB sources CONFIGURE_DEPENDS "${dir}/*.cpp")
  add_executable(example_${name} ${sources})
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE sensorimotor::sensorimotor sensorimotor::testbed opencv_imgcodecs opencv_videoio)
  target_compile_options(example_${name} PRIVATE ${SENSORIMOTOR_WARNINGS})
  list(APPEND SENSORIMOTOR_EXAMPLE_FILES "$<TARGET_FILE:example_${name}>")
endforeach()

# The list of example programs, one path a line, for scripts/dev demo.
list(JOIN SENSORIMOTOR_EXAMPLE_FILES "\n" example_lines)
file(GENERATE OUTPUT "${PROJECT_BINARY_DIR}/examples.txt" CONTENT "${example_lines}\n")

# The acceptance of 001 Fig. 9 as a test: the example's result lines must order the three
# methods' view areas 3 > 2 > 1 and keep the object centred within 3 px.
if(SENSORIMOTOR_BUILD_TESTS AND TARGET example_03_object_observation)
  add_test(NAME example.03_object_observation_fig9
           COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_03_object_observation>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fig9 -P "${CMAKE_CURRENT_SOURCE_DIR}/03_object_observation/check.cmake")
  set_tests_properties(example.03_object_observation_fig9 PROPERTIES LABELS example)
endif()

# The acceptance of 001 §III-IV (snapshot segmentation in the observe loop, the peers, Table I)
# as two tests, from the result lines of 04: on its default seeds 1-5 (tuned there) and on the
# unseen seeds 6-15. About 40 s a seed in release: out of the asan preset (label).
if(SENSORIMOTOR_BUILD_TESTS AND TARGET example_04_snapshot_segmentation)
  foreach(run IN ITEMS "acceptance;1-5" "unseen_seeds;6-15")
    list(GET run 0 what)
    list(GET run 1 seeds)
    add_test(NAME example.04_snapshot_segmentation_${what}
             COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_04_snapshot_segmentation> -DSEEDS=${seeds}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/snapshots_${what} -P "${CMAKE_CURRENT_SOURCE_DIR}/04_snapshot_segmentation/check.cmake")
    set_tests_properties(example.04_snapshot_segmentation_${what} PROPERTIES LABELS "example;acceptance" TIMEOUT 1200)
  endforeach()
endif()

# The acceptance of 000 Table III/IV (Exp. 1-3) as a test, from the result lines of 02.
if(SENSORIMOTOR_BUILD_TESTS AND TARGET example_02_body_definition)
  add_test(NAME example.02_body_definition_acceptance
           COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_02_body_definition>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/body -P "${CMAKE_CURRENT_SOURCE_DIR}/02_body_definition/check.cmake")
  # 3 min in release (Exp. 3(a) runs 20 seeds), far longer under ASan: the debug and asan test
  # presets leave it out (label).
  set_tests_properties(example.02_body_definition_acceptance PROPERTIES LABELS "example;acceptance" TIMEOUT 1800)
endif()

# The acceptance of 003 §2 (Table 1, Fig. 7-9) as a test, from the result lines of 06. The peer
# (cv::findEssentialMat + cv::recoverPose) needs calib3d, linked into the example only.
if(TARGET example_06_egomotion)
  target_link_libraries(example_06_egomotion PRIVATE opencv_calib3d)
  if(SENSORIMOTOR_BUILD_TESTS)
    add_test(NAME example.06_egomotion_acceptance
             COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_06_egomotion>
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/egomotion -P "${CMAKE_CURRENT_SOURCE_DIR}/06_egomotion/check.cmake")
    set_tests_properties(example.06_egomotion_acceptance PROPERTIES LABELS "example;acceptance" TIMEOUT 900)
  endif()
endif()

# The acceptance of 002 §5 (Fig. 6-8) as a test, from the result lines of 05: deliberation on
# always reaches the target, deliberation off at 300 ms step-by-step in >= 80 % of the trials,
# and the net's margin p_d falls with the longer delay.
if(SENSORIMOTOR_BUILD_TESTS AND TARGET example_05_humanoid_approach)
  add_test(NAME example.05_humanoid_approach_acceptance
           COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_05_humanoid_approach>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/approach -P "${CMAKE_CURRENT_SOURCE_DIR}/05_humanoid_approach/check.cmake")
  set_tests_properties(example.05_humanoid_approach_acceptance PROPERTIES LABELS "example;acceptance" TIMEOUT 900)
endif()

# What 07 reproduces of 003 §3-4 (Table 2's vocabulary and duals, the map, every route ending
# with a status, navigation_success >= 0.98) as a test, from its result lines on seeds 1-3 with
# 50 routes each (~3 min in release; far longer under ASan: out of the asan preset by its label).
if(SENSORIMOTOR_BUILD_TESTS AND TARGET example_07_topological_navigation)
  add_test(NAME example.07_topological_navigation_acceptance
           COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:example_07_topological_navigation>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/navigation -P "${CMAKE_CURRENT_SOURCE_DIR}/07_topological_navigation/check.cmake")
  set_tests_properties(example.07_topological_navigation_acceptance PROPERTIES LABELS "example;acceptance" TIMEOUT 1200)
endif()
