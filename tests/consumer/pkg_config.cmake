# Compiles SOURCE with the flags `pkg-config --cflags --libs sensorimotor` prints for the
# installed PREFIX, then runs it.
file(GLOB_RECURSE pc "${PREFIX}/*/pkgconfig/sensorimotor.pc")
get_filename_component(pc_dir "${pc}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
execute_process(COMMAND "${PKG_CONFIG}" --cflags --libs sensorimotor
                OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs sensorimotor failed (${result})")
endif()
message(STATUS "pkg-config: ${flags}")
separate_arguments(flags UNIX_COMMAND "${flags}")
separate_arguments(cxx_flags UNIX_COMMAND "${CXX_FLAGS}")
separate_arguments(link_flags UNIX_COMMAND "${LINK_FLAGS}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${CXX}" ${cxx_flags} "${SOURCE}" -o "${WORK}/consumer_pkg_config" ${flags} ${link_flags}
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "compiling with the pkg-config flags failed (${result})")
endif()
execute_process(COMMAND "${WORK}/consumer_pkg_config" RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the pkg-config consumer failed (${result})")
endif()
