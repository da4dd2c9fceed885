# Google Benchmark's own output flags work on sensorimotor_bench (ctest bench.formats):
#   --benchmark_format=json   stdout is one JSON document with every benchmark, the ratio
#                             table goes to stderr;
#   --benchmark_out=FILE --benchmark_out_format=csv   FILE is Google Benchmark's CSV.
# Usage: cmake -DBENCH=<sensorimotor_bench> -DWORK=<dir> -P check_formats.cmake
file(MAKE_DIRECTORY "${WORK}")
set(csv "${WORK}/bench.csv")
file(REMOVE "${csv}")
execute_process(
  COMMAND "${BENCH}" --benchmark_format=json --benchmark_min_time=0 --benchmark_repetitions=1
          --benchmark_report_aggregates_only=false "--benchmark_out=${csv}" --benchmark_out_format=csv
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sensorimotor_bench failed (${rc}):\n${err}")
endif()

string(JSON count ERROR_VARIABLE json_error LENGTH "${out}" benchmarks)
if(json_error)
  message(FATAL_ERROR "stdout of --benchmark_format=json is not Google Benchmark's JSON: ${json_error}\n--- stdout:\n${out}")
endif()
if(count LESS 10)
  message(FATAL_ERROR "the JSON lists ${count} benchmarks, expected every one (>= 10)")
endif()
string(JSON first GET "${out}" benchmarks 0 name)
string(JSON unit GET "${out}" benchmarks 0 time_unit)
if(NOT first MATCHES "^BM_" OR NOT unit STREQUAL "us")
  message(FATAL_ERROR "unexpected first benchmark: name '${first}', time_unit '${unit}'")
endif()
if(NOT err MATCHES "sensorimotor ratio table")
  message(FATAL_ERROR "the ratio table is missing from stderr:\n${err}")
endif()

if(NOT EXISTS "${csv}")
  message(FATAL_ERROR "--benchmark_out=${csv} wrote nothing")
endif()
# The file opens with the run's context (date, CPU), then the CSV header and one row a run.
file(STRINGS "${csv}" rows)
list(FIND rows "name,iterations,real_time,cpu_time,time_unit,bytes_per_second,items_per_second,label,error_occurred,error_message" header)
list(FILTER rows INCLUDE REGEX "^\"BM_")
list(LENGTH rows n)
if(header LESS 0 OR n LESS count)
  message(FATAL_ERROR "--benchmark_out_format=csv: header at line ${header}, ${n} benchmark rows (JSON: ${count})")
endif()
message(STATUS "json: ${count} benchmarks, first ${first}; csv: ${n} rows")
