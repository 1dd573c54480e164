cmake_minimum_required(VERSION 3.25)
project(fragkit VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Impact fragmentation: scan analysis, bonded-particle DEM, power-law fits")

# A module that is switched off is neither found nor built: a lab that only fits
# needs neither CGAL nor OpenCV.
option(FRAGKIT_WITH_FIT "Build the fit module (fragfit; needs GSL)" ON)
option(FRAGKIT_WITH_IMAGING "Build the imaging module (fragscan; needs OpenCV)" ON)
option(FRAGKIT_WITH_SIM "Build the simulation module (fragsim; needs CGAL, Eigen, OpenMP)" ON)
option(FRAGKIT_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FRAGKIT_BUILD_BENCH "Build the benchmarks in tests/bench" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra)

# Tuned for the build machine's CPU by default (FMA, AVX2, AVX-512 where present: the
# engine's beam kernel runs 4 beams a vector). OFF gives a portable x86-64 build.
option(FRAGKIT_NATIVE "Compile with -march=native (when the compiler accepts it)" ON)
if(FRAGKIT_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native FRAGKIT_HAVE_MARCH_NATIVE)
  if(FRAGKIT_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# core/ (fragkit::core) is the meeting point of all modules and always built; every module
# depends on it and on nothing else of fragkit. studies/ (sweeps, series analysis,
# precision, calibration, largest fragments) joins sim and fit and is built only when both are.
set(FRAGKIT_BUILD_STUDIES OFF)
if(FRAGKIT_WITH_SIM AND FRAGKIT_WITH_FIT)
  set(FRAGKIT_BUILD_STUDIES ON)
endif()

add_subdirectory(core)
if(FRAGKIT_WITH_FIT)
  add_subdirectory(fit)
endif()
if(FRAGKIT_WITH_IMAGING)
  add_subdirectory(imaging)
endif()
if(FRAGKIT_WITH_SIM)
  add_subdirectory(sim)
endif()
if(FRAGKIT_BUILD_STUDIES)
  add_subdirectory(studies)
endif()

if(FRAGKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
