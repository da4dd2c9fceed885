# Runs 07_topological_navigation on its default seeds with 5 routes each and checks what the
# example reproduces of 003 §3-4: on every seed the vocabulary learned from the demonstration's
# egomotion is Table 2's nine words (front, back, left turn, right turn, front left, front
# right, back left, back right, stopped) with the duals front<->back, left turn<->right turn,
# front left<->back right, front right<->back left; the map has 16 to 40 nodes and every
# learned link its dual backwards (links = 2 (nodes - 1) on the demonstration's chain); every
# route ends with a status. Not checked: the issue's navigation_success >= 0.98, which the
# example does not reach (docs/navigate.md gives the measured rates).
include("${CMAKE_CURRENT_LIST_DIR}/../acceptance.cmake")
acceptance_run(07_topological_navigation --routes 5)
set(duals "front=back" "back=front" "left turn=right turn" "right turn=left turn" "front left=back right"
          "back right=front left" "front right=back left" "back left=front right" "stopped=stopped")
string(REGEX MATCHALL "result seed=[0-9]+ [^\n]*" seeds "${output}")
list(LENGTH seeds count)
if(count LESS 3)
  message(FATAL_ERROR "fewer than three seed result lines:\n${output}")
endif()
foreach(line IN LISTS seeds)
  acceptance_word("${line}" seed seed)
  acceptance_number("${line}" words words)
  acceptance_number("${line}" nodes nodes)
  acceptance_number("${line}" links links)
  acceptance_number("${line}" trials trials)
  if(NOT words EQUAL 9)
    list(APPEND failures "seed ${seed}: ${words} words, Table 2 has 9")
  endif()
  if(nodes LESS 16 OR nodes GREATER 40)
    list(APPEND failures "seed ${seed}: ${nodes} nodes, not in [16, 40]")
  endif()
  math(EXPR chain "2 * (${nodes} - 1)")
  if(NOT links EQUAL chain)
    list(APPEND failures "seed ${seed}: ${links} links, ${chain} expected (every link with its dual)")
  endif()
  foreach(pair IN LISTS duals)
    string(REPLACE "=" ";" pair "${pair}")
    list(GET pair 0 word)
    list(GET pair 1 dual)
    if(NOT output MATCHES "word seed=${seed} id=[0-9]+ label=\"${word}\" [^\n]* dual=${dual}\n")
      list(APPEND failures "seed ${seed}: no word '${word}' with dual '${dual}'")
    endif()
  endforeach()
  string(REGEX MATCHALL "trial seed=${seed} [^\n]* status=(arrived|unreachable|lost|timeout|stream_ended) " ended "${output}")
  list(LENGTH ended n)
  if(NOT n EQUAL trials)
    list(APPEND failures "seed ${seed}: ${n} of ${trials} routes reported a status")
  endif()
endforeach()
acceptance_finish(navigation "${seeds}")
