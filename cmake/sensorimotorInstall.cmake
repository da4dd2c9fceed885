# Install rules: every module target, its headers, the CMake package (components =
# modules) and a pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(SENSORIMOTOR_MODULES GLOBAL PROPERTY SENSORIMOTOR_MODULES)
get_property(SENSORIMOTOR_COMPILED_MODULES GLOBAL PROPERTY SENSORIMOTOR_COMPILED_MODULES)

set(SENSORIMOTOR_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/sensorimotor")

foreach(module IN LISTS SENSORIMOTOR_MODULES)
  install(
    TARGETS sensorimotor_${module}
    EXPORT sensorimotorTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS sensorimotor EXPORT sensorimotorTargets)

install(
  EXPORT sensorimotorTargets
  NAMESPACE sensorimotor::
  FILE sensorimotorTargets.cmake
  DESTINATION ${SENSORIMOTOR_CMAKE_DIR})

configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/sensorimotorConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/sensorimotorConfig.cmake"
  INSTALL_DESTINATION ${SENSORIMOTOR_CMAKE_DIR})
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/sensorimotorConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/sensorimotorConfig.cmake"
              "${PROJECT_BINARY_DIR}/sensorimotorConfigVersion.cmake"
        DESTINATION ${SENSORIMOTOR_CMAKE_DIR})

# pkg-config: libraries in link order (a module before the modules it uses).
set(SENSORIMOTOR_PC_LIBS "")
list(REVERSE SENSORIMOTOR_COMPILED_MODULES)
foreach(module IN LISTS SENSORIMOTOR_COMPILED_MODULES)
  string(APPEND SENSORIMOTOR_PC_LIBS " -lsensorimotor_${module}")
endforeach()
# Relocatable: the prefix is found from the .pc file's own directory.
file(RELATIVE_PATH SENSORIMOTOR_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" SENSORIMOTOR_PC_TO_PREFIX "${SENSORIMOTOR_PC_TO_PREFIX}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/sensorimotor.pc.in" "${PROJECT_BINARY_DIR}/sensorimotor.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/sensorimotor.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/sensorimotor)

# ROS 2 / colcon: the package manifest where ROS tools look for it, and the ament index marker
# that makes `ros2 pkg prefix sensorimotor` find an install (an empty file, as ament writes).
install(FILES "${PROJECT_SOURCE_DIR}/package.xml" DESTINATION ${CMAKE_INSTALL_DATADIR}/sensorimotor)
file(WRITE "${PROJECT_BINARY_DIR}/ament_index/sensorimotor" "")
install(FILES "${PROJECT_BINARY_DIR}/ament_index/sensorimotor"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ament_index/resource_index/packages)
