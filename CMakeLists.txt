cmake_minimum_required(VERSION 3.25)
project(hrcsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HRCSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HRCSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HRCSIM_MPI "Also build hrcsim-mpi (Boost.MPI, Open MPI): long jobs run across mpirun's ranks" OFF)
option(HRCSIM_UNITY "Unity build: compile each target's sources in batches (templates instantiated once per batch)" ON)
option(HRCSIM_PYTHON "Build the Python module (pybind11), when pybind11 and the Python headers are found" ON)
option(HRCSIM_FUZZ "Also build the libFuzzer targets (clang; implies the sanitizers)" OFF)

if(HRCSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HRCSIM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(HRCSIM_SANITIZE ON)
endif()

# libFuzzer's coverage feedback, for the code the fuzz targets reach: their entry points and the
# libraries they link (common, sim, stats); libFuzzer's main only in the targets. Not in lab, the
# CLI or the tests, where it fed no fuzzer and cost 8 % of their compile time.
function(hrcsim_fuzz_coverage target)
  if(HRCSIM_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

if(HRCSIM_SANITIZE)
  # Any report is a failure: UBSan aborts instead of printing and continuing.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(HRCSIM_PYTHON)
  # The static libraries are linked into the Python extension, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # Position-independent code alone would let the dynamic linker interpose any of our functions,
  # so GCC would not inline across them: 2 % more instructions per study (callgrind).
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
endif()

# A clean build in batches took 238 s against 377 s file by file (the hrcsim target, 2 cores):
# the heavy templates (nlohmann-json, CLI11, Boost.Math) are instantiated and optimised once per
# batch rather than once per file. Batches of 16 files took 6 % less compile time than CMake's
# default 8 (945 against 1004 s of compile jobs, every target, built side by side).
# -DHRCSIM_UNITY=OFF for quicker rebuilds of one edited file.
set(CMAKE_UNITY_BUILD ${HRCSIM_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16 CACHE STRING "Source files per unity batch")

# Builds that repeat (a second build folder of the same sources, a rebuild after `git clean`) are
# served from ccache when it is installed (Debian: ccache); a fresh machine without it builds as
# before. Paths are hashed relative to the source folder, so another clone with its build folder
# inside it hits the same cache; the precompiled headers need the pch sloppiness to be cached.
option(HRCSIM_CCACHE "Compile through ccache when it is installed" ON)
find_program(HRCSIM_CCACHE_PROGRAM ccache)
if(HRCSIM_CCACHE AND HRCSIM_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${HRCSIM_CCACHE_PROGRAM})
  message(STATUS "hrcsim: compiling through ${HRCSIM_CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/precompiled_headers.cmake)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt 2.6 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto) # SHA-256 of the files answers are made from
# Random123 (counter-based generators; Debian: librandom123-dev) is headers only, with no CMake
# package: find the header and wrap it in a target. SYSTEM keeps our warning flags off its code.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(Random123::Random123 INTERFACE IMPORTED)
target_include_directories(Random123::Random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
if(HRCSIM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_package(Boost 1.74 REQUIRED COMPONENTS mpi serialization)
endif()

# Extra compile flags for the layers that translate and orchestrate (jobs/, app/): option parsing,
# request checks, table and report writing, code that runs a few times per command while the
# studies it starts run in sim/ and lab/. A Release build gives them -O1: the hrcsim target took
# 579 compile-seconds against 668 at -O3 (jobs 133 against 194, app 77 against 105; built side by
# side), with the same bytes and the same run times (replicate --seeds 200, a sweep, analyze of
# 300 000 rows). The sanitizer build gives them -O0 (scripts/fuzz.sh).
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(hrcsim_glue_default -O1)
else()
  set(hrcsim_glue_default "")
endif()
set(HRCSIM_GLUE_FLAGS "${hrcsim_glue_default}" CACHE STRING
    "Extra compile flags for jobs/ and app/ (Release: -O1; the sanitizer build: -O0)")
# Where two objects instantiate the same template or inline function (nlohmann-json, std::string,
# Eigen), the linker keeps the first copy it meets. Programs list the computing libraries' objects
# first (the tests all the libraries' objects, in this order; hrcsim and the Python module the
# computing ones, before the archives), so the code that computes runs with the build's flags.
set(hrcsim_computing_objects)
foreach(library hrcsim_sim hrcsim_stats hrcsim_common hrcsim_lab)
  list(APPEND hrcsim_computing_objects $<TARGET_OBJECTS:${library}>)
endforeach()
set(hrcsim_library_objects ${hrcsim_computing_objects} $<TARGET_OBJECTS:hrcsim_jobs> $<TARGET_OBJECTS:hrcsim_cli>)

add_subdirectory(common)
add_subdirectory(stats)
add_subdirectory(sim)
add_subdirectory(lab)
add_subdirectory(jobs)
add_subdirectory(app)
# A string as given on the command line ("-O1 -g"): split into the compiler's arguments.
separate_arguments(hrcsim_glue_options NATIVE_COMMAND "${HRCSIM_GLUE_FLAGS}")
foreach(glue hrcsim_jobs hrcsim_cli)
  target_compile_options(${glue} PRIVATE ${hrcsim_glue_options})
endforeach()
foreach(fuzzed hrcsim_common hrcsim_sim hrcsim_stats)
  hrcsim_fuzz_coverage(${fuzzed})
endforeach()

# `cmake --install build --prefix ~/.local`: the program, and the files it ships with (the paper
# scenario and its calibration, the paper's claims, the plotting scripts) in share/hrcsim, where
# the program finds them wherever the source tree is (lab::shipped_file).
install(TARGETS hrcsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(HRCSIM_MPI)
  install(TARGETS hrcsim-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
set(hrcsim_share ${CMAKE_INSTALL_DATADIR}/hrcsim)
install(FILES scenarios/paper.json scenarios/calibration_start.json scenarios/README.md
        DESTINATION ${hrcsim_share}/scenarios)
install(FILES data/calibrated.json data/calibration_start.json data/calibration_report.json
              data/paper_targets.json data/priors.json data/priors_boxes.json data/README.md
        DESTINATION ${hrcsim_share}/data)
install(FILES data/examples/pilot_study.csv DESTINATION ${hrcsim_share}/data/examples)
install(FILES data/posterior/particles.csv data/posterior/generations.csv data/posterior/posterior.json
        DESTINATION ${hrcsim_share}/data/posterior)
file(GLOB hrcsim_plot_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/plot_*.sh)
install(PROGRAMS ${hrcsim_plot_scripts} scripts/install_packages.sh scripts/require_gnuplot.sh scripts/simpy_workcell.py
        DESTINATION ${hrcsim_share}/scripts)

if(HRCSIM_PYTHON)
  # Debian's interpreter, which has pybind11, NumPy and pandas, unless one is named: a python3
  # earlier on PATH (pyenv, a venv without them) would build a module for the wrong interpreter.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "hrcsim: Python module not built (needs pybind11-dev and python3-dev)")
  endif()
endif()

if(HRCSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
