# Asks for sensorimotor REQUEST_VERSION with REQUEST_COMPONENTS; used by the tests that
# expect find_package to refuse.
cmake_minimum_required(VERSION 3.24)
project(consumer_request LANGUAGES CXX)
find_package(sensorimotor ${REQUEST_VERSION} REQUIRED COMPONENTS ${REQUEST_COMPONENTS})
