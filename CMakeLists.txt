cmake_minimum_required(VERSION 3.25)
project(hilgate VERSION 0.1.0 DESCRIPTION "Hardware-in-the-loop sensor gateway" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HILGATE_HARDWARE "Build the transports (libserialport, libmodbus, libgpiod, SocketCAN), the bridge and the CLI" ON)
option(HILGATE_FUZZ "Build the fuzz targets with libFuzzer (clang); otherwise they build as corpus replayers" OFF)
option(HILGATE_BENCH "Build the Google Benchmark programs in bench/" ON)
set(HILGATE_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread (tools/dev sanitize)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(HILGATE_SANITIZE)
  # Every target, so the integration and VM tests run the instrumented binary; UBSan findings abort the test.
  add_compile_options(-fsanitize=${HILGATE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HILGATE_SANITIZE})
endif()
if(HILGATE_FUZZ)
  # The libraries carry the fuzzer's coverage too (only the fuzz targets link the libFuzzer main).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are an error on our code only; third-party headers come in as SYSTEM.
add_library(hilgate_warnings INTERFACE)
target_compile_options(hilgate_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation at -O2/-O3 (GCC bug 105651).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

find_package(tl-expected REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_subdirectory(drivers)
add_subdirectory(models)
if(HILGATE_HARDWARE)
  add_subdirectory(bridge)
endif()

enable_testing()
# bench/ before tests/: the VM tests run the CAN forwarding harness built there.
if(HILGATE_BENCH AND NOT HILGATE_FUZZ)
  add_subdirectory(bench)
endif()
add_subdirectory(tests)
