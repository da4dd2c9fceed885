# sensorimotor_add_module(<name> [SOURCES <file>...] [DEPENDS <module>...])
#
# Creates the target sensorimotor_<name> with alias sensorimotor::<name> and export name
# <name>. Its public headers are include/sensorimotor/<name>.hpp and
# include/sensorimotor/<name>/*.hpp, registered as a HEADERS file set and verified to
# compile alone (VERIFY_INTERFACE_HEADER_SETS; build target all_verify_interface_header_sets).
# Without SOURCES the module is an INTERFACE (header-only) library. Every module links
# core's dependencies (Eigen, OpenCV core/imgproc), the modules it DEPENDS on, and joins
# the umbrella target sensorimotor::sensorimotor and the export set sensorimotorTargets.
function(sensorimotor_add_module name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "SOURCES;DEPENDS")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sensorimotor_add_module(${name}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()

  set(target sensorimotor_${name})
  set(umbrella "${PROJECT_SOURCE_DIR}/include/sensorimotor/${name}.hpp")
  if(NOT EXISTS "${umbrella}")
    message(FATAL_ERROR "sensorimotor_add_module(${name}): missing umbrella header ${umbrella}")
  endif()
  file(GLOB headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/sensorimotor/${name}/*.hpp")

  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    set(scope PUBLIC)
    target_compile_options(${target} PRIVATE ${SENSORIMOTOR_WARNINGS})
    # libsensorimotor_<name>.so.<version> with soname .so.<SOVERSION>: major.minor while the
    # major version is 0 (0.x releases may change the ABI), the major version after.
    if(PROJECT_VERSION_MAJOR EQUAL 0)
      set(soversion "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
    else()
      set(soversion "${PROJECT_VERSION_MAJOR}")
    endif()
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION}
                                               SOVERSION ${soversion})
    set_property(GLOBAL APPEND PROPERTY SENSORIMOTOR_COMPILED_MODULES ${name})
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(sensorimotor::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} VERIFY_INTERFACE_HEADER_SETS ON)

  target_sources(${target} ${scope} FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include"
                 FILES "${umbrella}" ${headers})
  target_compile_features(${target} ${scope} cxx_std_17)
  target_link_libraries(${target} ${scope} Eigen3::Eigen ${OpenCV_LIBS})
  foreach(dep IN LISTS ARG_DEPENDS)
    if(NOT TARGET sensorimotor_${dep})
      message(FATAL_ERROR "sensorimotor_add_module(${name}): module '${dep}' must be added before it")
    endif()
    target_link_libraries(${target} ${scope} sensorimotor::${dep})
  endforeach()

  target_link_libraries(sensorimotor INTERFACE ${target})
  set_property(GLOBAL APPEND PROPERTY SENSORIMOTOR_MODULES ${name})
  # "<name>=<dep>,<dep>": the DEPENDS line, for the module-rule test (tests/rules/).
  list(JOIN ARG_DEPENDS "," deps)
  set_property(GLOBAL APPEND PROPERTY SENSORIMOTOR_MODULE_DEPENDS "${name}=${deps}")
endfunction()
