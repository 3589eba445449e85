cmake_minimum_required(VERSION 3.25)
project(pdamp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PDAMP_NATIVE "Optimise for the build machine's processor (-march=native)" ON)
option(PDAMP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PDAMP_BUILD_BENCH "Build the Google Benchmark programs" ON)
# make test-sanitize and make fuzz (docs/reliability.md, "Sanitizers" and "Fuzzing"): both are meant for clang 14.
option(PDAMP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PDAMP_BUILD_FUZZERS "Build the libFuzzer harnesses of tests/fuzz (clang; implies PDAMP_SANITIZE)" OFF)
# Runs across processes (docs/scaling.md): OpenMPI from Debian. Off by default: make run and make test build
# without it, and make test builds the MPI tests in a second build folder when mpicxx is there.
option(PDAMP_MPI "Build with MPI (core/communicator.hpp)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # No errno from sqrt and friends: lets sqrt compile to one instruction (we never read errno).
  add_compile_options(-O3 -fno-math-errno)
  if(PDAMP_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
if(PDAMP_SANITIZE OR PDAMP_BUILD_FUZZERS)
  # -march=native as in Release, so that the AVX-512 contact kernel (dem/contact_batch.hpp) is the one checked.
  # Any undefined behaviour stops the program, as an ASan report does, so that a test cannot pass over one.
  set(PDAMP_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${PDAMP_SANITIZE_FLAGS} -fno-math-errno)
  add_link_options(${PDAMP_SANITIZE_FLAGS})
  if(PDAMP_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
if(PDAMP_BUILD_FUZZERS)
  # Coverage for libFuzzer in every library; the harnesses add -fsanitize=fuzzer (libFuzzer's main).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# SuiteSparse on Debian 12 ships no CMake package for CHOLMOD; find it directly.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
# OpenBLAS explicitly: CHOLMOD's supernodal factorisation is BLAS-bound and the reference BLAS is ~5x slower.
find_library(OPENBLAS_LIBRARY NAMES openblas PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread REQUIRED)
# Spectra (eigenvalues by shift-invert on the CHOLMOD factor) is header-only.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsShiftSolver.h REQUIRED)
add_library(pdamp_cholmod INTERFACE)
target_include_directories(pdamp_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR} ${SPECTRA_INCLUDE_DIR})
target_link_libraries(pdamp_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY} ${OPENBLAS_LIBRARY})


# Each module is a library; its sources are every .cpp in its folder, so modules grow without touching this file.
# The dependency graph (docs/architecture.md) is enforced by the link lines below: core <- dem, fem, analysis
# <- coupling <- scenario <- io <- app.
function(pdamp_module name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(sources)
    add_library(pdamp_${name} STATIC ${sources})
    target_include_directories(pdamp_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  else()
    add_library(pdamp_${name} INTERFACE)
    target_include_directories(pdamp_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  endif()
endfunction()

function(pdamp_link name)
  get_target_property(type pdamp_${name} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(pdamp_${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(pdamp_${name} PUBLIC ${ARGN})
  endif()
endfunction()

pdamp_module(core)
pdamp_link(core fmt::fmt OpenMP::OpenMP_CXX)
if(PDAMP_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  pdamp_link(core MPI::MPI_CXX)
  target_compile_definitions(pdamp_core PRIVATE PDAMP_MPI)
endif()
target_compile_definitions(pdamp_core PUBLIC PDAMP_VERSION="${PROJECT_VERSION}")
pdamp_module(dem)
pdamp_link(dem pdamp_core)
pdamp_module(fem)
pdamp_link(fem pdamp_core Eigen3::Eigen pdamp_cholmod)
pdamp_module(analysis)
pdamp_link(analysis pdamp_core)
pdamp_module(coupling)
pdamp_link(coupling pdamp_dem pdamp_fem)
pdamp_module(scenario)
pdamp_link(scenario pdamp_coupling pdamp_analysis)
pdamp_module(io)
pdamp_link(io pdamp_scenario yaml-cpp)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/app/*.cpp)
add_executable(pdamp ${app_sources})
target_link_libraries(pdamp PRIVATE pdamp_io CLI11::CLI11)
target_compile_definitions(pdamp PRIVATE PDAMP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(PDAMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDAMP_BUILD_TESTS OR PDAMP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(PDAMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
