cmake_minimum_required(VERSION 3.25)
project(afada VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Active environments for robot and vehicle traffic, coupled to SUMO")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AFADA_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(AFADA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AFADA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AFADA_BUILD_BENCHMARKS "Build the Google Benchmark kernels" ON)
option(AFADA_WITH_SUMO "Build the SUMO adapter (needs Debian's sumo package)" ON)

find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(EXPAT REQUIRED)  # SUMO's XML files (parking demand and outputs)
find_package(Threads REQUIRED)  # SideThread: the cells beside SUMO's step
if(AFADA_WITH_SUMO)
  find_package(SUMO REQUIRED CONFIG PATHS /usr/share/sumo/cmake)
endif()

# Project-wide warning and sanitizer flags, applied target by target.
add_library(afada_options INTERFACE)
target_compile_options(afada_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference
  $<$<BOOL:${AFADA_WERROR}>:-Werror>)
if(AFADA_SANITIZE)
  target_compile_options(afada_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(afada_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)

if(AFADA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AFADA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
