cmake_minimum_required(VERSION 3.24)
project(consumer_find_package LANGUAGES CXX)

find_package(sensorimotor 0.1 REQUIRED COMPONENTS core robot saliency)
if(NOT sensorimotor_core_FOUND OR NOT sensorimotor_robot_FOUND)
  message(FATAL_ERROR "components core and robot not reported found")
endif()
if(NOT TARGET sensorimotor::core OR NOT TARGET sensorimotor::robot OR NOT TARGET sensorimotor::saliency
   OR NOT TARGET sensorimotor::sensorimotor)
  message(FATAL_ERROR "imported targets missing")
endif()

add_executable(consumer_find_package main.cpp)
target_link_libraries(consumer_find_package PRIVATE sensorimotor::core sensorimotor::robot sensorimotor::saliency)
