# fuzzyrl: learn interpretable fuzzy controllers from recorded plant data and run
# them in a real-time controller over Fast DDS. One target per folder; the folders
# are the architecture (see README.md and docs/).
cmake_minimum_required(VERSION 3.25)
project(fuzzyrl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in build/bin, libraries in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FUZZYRL_NATIVE "Tune for this CPU (-march=native); the fitness engine is 3-5x faster with it" ON)
set(FUZZYRL_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
option(FUZZYRL_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
# OFF in the sanitizer presets: without the `fuzzyrl` command line, its tests and the
# integration tests that drive it drop out, and what is left is the libraries, the
# controller binary and the unit tests (tools/test-sanitizers).
option(FUZZYRL_BUILD_CLI "Build the fuzzyrl command line (tools/) and the tests that run it" ON)
option(FUZZYRL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; on in preset asan; tools/fuzz runs them)" OFF)

include(cmake/warnings.cmake)
include(cmake/sanitizers.cmake)

# Native tuning is global so that Eigen's kernels and the 16-float vectors of
# trainer/model/simd.hpp agree across translation units. FUZZYRL_MARCH_NATIVE lets
# tests/trainer_model/simd_test.cpp check that the build really got it (without it the
# fitness engine runs about 20x slower and nothing else fails).
if(FUZZYRL_NATIVE)
  add_compile_options(-march=native)
  add_compile_definitions(FUZZYRL_MARCH_NATIVE)
endif()

# Third-party dependencies, all from Debian packages (tools/setup installs them).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
# Bullet's shipped BulletConfig.cmake is broken; its pkg-config file is not. The
# double-precision build is required for the cart-pole's accuracy.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(GTest REQUIRED)
if(FUZZYRL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
pkg_check_modules(FUZZYLITE IMPORTED_TARGET fuzzylite)
# Optional: the searches' scale-out over ranks (trainer/distributed). tools/setup
# installs OpenMPI; without it the build runs every command as one process.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  message(STATUS "fuzzyrl: MPI found (${MPIEXEC_EXECUTABLE}): searches can spread over ranks")
else()
  message(STATUS "fuzzyrl: MPI not found: every command runs as one process")
endif()

# The Fast DDS profile every participant of the project loads by default.
set(FUZZYRL_DDS_PROFILE "${PROJECT_SOURCE_DIR}/config/dds/localhost_only.xml")

enable_testing()
add_subdirectory(idl)
add_subdirectory(rt_controller)
add_subdirectory(plants)
add_subdirectory(trainer)
add_subdirectory(hil)
if(FUZZYRL_BUILD_CLI)
  add_subdirectory(tools)
endif()
add_subdirectory(tests)
