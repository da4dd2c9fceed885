# Shared by the examples' check.cmake scripts (run with cmake -P, EXAMPLE and OUT defined):
# run an example, read numbers off its `result …` lines, report every failed check at once.

# acceptance_run(<name> [args…]): runs EXAMPLE --out OUT args…; its standard output in
# `output`; a non-zero exit fails the test.
macro(acceptance_run name)
  file(MAKE_DIRECTORY "${OUT}")
  execute_process(COMMAND "${EXAMPLE}" --out "${OUT}" ${ARGN} OUTPUT_VARIABLE output RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${name} failed (${result}):\n${output}")
  endif()
  set(failures "")
endmacro()

# acceptance_number(<line> <key> <out>): the decimal number after " key=" in line (a line
# without it, or with nan, inf or a word there, fails the test: CMake compares words as
# false, which would let a check pass).
function(acceptance_number line key out)
  if(NOT line MATCHES " ${key}=([0-9]+(\\.[0-9]+)?)( |$)")
    message(FATAL_ERROR "no number for ${key} in: ${line}")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

# acceptance_word(<line> <key> <out>): the token after " key=" in line.
function(acceptance_word line key out)
  if(NOT line MATCHES " ${key}=([0-9a-z_.-]+)")
    message(FATAL_ERROR "no ${key} in: ${line}")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

# acceptance_finish(<what> <summary>): fails with every entry of `failures` and the output,
# else prints "<what> acceptance met" and the summary.
macro(acceptance_finish what summary)
  if(failures)
    list(JOIN failures "\n" text)
    message(FATAL_ERROR "acceptance not met:\n${text}\n\n${output}")
  endif()
  message(STATUS "${what} acceptance met:\n${summary}")
endmacro()
