# The testbed: synthetic robot and worlds implementing the robot interfaces. Not installed.
file(GLOB SENSORIMOTOR_TESTBED_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(sensorimotor_testbed STATIC ${SENSORIMOTOR_TESTBED_SOURCES})
add_library(sensorimotor::testbed ALIAS sensorimotor_testbed)
target_include_directories(sensorimotor_testbed PUBLIC include)
target_link_libraries(sensorimotor_testbed PUBLIC sensorimotor::sensorimotor)
target_compile_options(sensorimotor_testbed PRIVATE ${SENSORIMOTOR_WARNINGS})
