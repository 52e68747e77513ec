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

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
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
