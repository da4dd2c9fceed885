# The module rule (README, "Modules"): a module includes only itself, core's headers and the modules its
# sensorimotor_add_module(... DEPENDS ...) line names. Reads every #include of
# include/sensorimotor/<module>.hpp, include/sensorimotor/<module>/*.hpp and src/<module>/*,
# and fails naming each file that breaks the rule.
#
# Usage: cmake -DSOURCE_DIR=<repo> "-DMODULES=core=;robot=core;..." -P module_includes.cmake
#   MODULES: one <module>=<dep>,<dep>... entry per module (the DEPENDS lines).
# Quoted includes may name files of the module's own src/ folder or of src/common/ (the
# private SIMD preamble, not a module).
cmake_minimum_required(VERSION 3.24)
set(violations "")
set(names "")
foreach(entry IN LISTS MODULES)
  string(REGEX REPLACE "=.*" "" module "${entry}")
  list(APPEND names ${module})
endforeach()

foreach(entry IN LISTS MODULES)
  string(REGEX REPLACE "=.*" "" module "${entry}")
  string(REGEX REPLACE "^[^=]*=" "" deps "${entry}")
  string(REPLACE "," ";" deps "${deps}")
  set(allowed ${module} ${deps})
  file(GLOB files "${SOURCE_DIR}/include/sensorimotor/${module}.hpp" "${SOURCE_DIR}/include/sensorimotor/${module}/*"
       "${SOURCE_DIR}/src/${module}/*")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    file(RELATIVE_PATH shown "${SOURCE_DIR}" "${file}")
    foreach(line IN LISTS lines)
      if(line MATCHES "<sensorimotor/([A-Za-z0-9_]+)(/|\\.hpp)")
        set(used "${CMAKE_MATCH_1}")
        if(NOT used IN_LIST allowed)
          string(APPEND violations "\n  ${shown}: includes module '${used}', not in DEPENDS of '${module}' (${deps})")
        endif()
      elseif(line MATCHES "\"\\.\\./([A-Za-z0-9_]+)/")
        set(used "${CMAKE_MATCH_1}")
        if(NOT used STREQUAL "common" AND NOT used IN_LIST allowed)
          string(APPEND violations "\n  ${shown}: includes src/${used}/, not in DEPENDS of '${module}' (${deps})")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations)
  message(FATAL_ERROR "module rule broken:${violations}")
endif()
list(LENGTH names n)
message(STATUS "module rule holds for ${n} modules")
