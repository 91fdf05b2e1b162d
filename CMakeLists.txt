cmake_minimum_required(VERSION 3.22)
project(helm_explore VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(HELM_BUILD_TESTS "Build the unit and integration tests" ON)

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(octomap REQUIRED)
find_package(CURL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
set(HELM_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's Python (sees python3-grpcio)")

# Warnings for our own targets only.
add_library(helm_warnings INTERFACE)
# Designated initializers that leave trailing members at their defaults are idiomatic C++20.
target_compile_options(helm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-sign-compare
                                               -Wno-missing-field-initializers)

if(HELM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()

# helm_add_test(NAME SOURCES ... LIBS ...): a GoogleTest binary registered with ctest. Tests
# find the shared data folder through HELM_SHARED_DIR (skipping cleanly when it is absent).
set(HELM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder beside the repo")
function(helm_add_test name)
  if(NOT HELM_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main helm_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "HELM_SHARED_DIR=${HELM_SHARED_DIR}")
endfunction()

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(services/simulation)
add_subdirectory(services/mapping)
add_subdirectory(services/preference)
add_subdirectory(services/graph)
add_subdirectory(services/prompt)
add_subdirectory(services/llm_gateway)
add_subdirectory(services/mission)
add_subdirectory(tools)
add_subdirectory(tests)
