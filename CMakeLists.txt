cmake_minimum_required(VERSION 3.25)
project(unstuck VERSION 0.1.0 LANGUAGES CXX)

option(UNSTUCK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(UNSTUCK_BUILD_BENCH "Build the Google Benchmark suite" OFF)
option(UNSTUCK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UNSTUCK_WERROR "Treat warnings as errors" OFF)
option(UNSTUCK_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings and floating-point rules for every target of the project. No FMA contraction and no
# fast-math: results must be bit-identical across build types and machines.
add_library(unstuck_options INTERFACE)
target_compile_options(unstuck_options INTERFACE -Wall -Wextra -Wpedantic -ffp-contract=off)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s string concatenation (GCC bug
# 105329); the warning is off for that compiler only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(unstuck_options INTERFACE -Wno-restrict)
endif()
if(UNSTUCK_WERROR)
  target_compile_options(unstuck_options INTERFACE -Werror)
endif()
if(UNSTUCK_SANITIZE)
  target_compile_options(unstuck_options INTERFACE -fsanitize=address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(unstuck_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
if(UNSTUCK_BUILD_FUZZ)
  # Everything instrumented for coverage-guided fuzzing under ASan + UBSan; toml++ compiled from
  # its headers (not the prebuilt library) so that the fuzzer sees inside the parser too.
  target_compile_options(unstuck_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(unstuck_options INTERFACE -fsanitize=address,undefined)
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_COMPILE_OPTIONS -DTOML_HEADER_ONLY=1)
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

# The simulation core: no files, terminal or graphics.
add_library(unstuck_core
  src/core/ctrnn.cpp
  src/core/detectors.cpp
  src/core/error.cpp
  src/core/experiment.cpp
  src/core/forager.cpp
  src/core/forager_batch.cpp
  src/core/forager_batch_avx2.cpp
  src/core/forager_batch_avx512.cpp
  src/core/geometry.cpp
  src/core/paper_scenario.cpp
  src/core/reachability.cpp
  src/core/stats.cpp
  src/core/trial.cpp
)
target_include_directories(unstuck_core PUBLIC include)
target_link_libraries(unstuck_core PUBLIC unstuck_options Threads::Threads)

# Files in and out: scenario TOML, results JSON, CSV traces and sensor logs.
add_library(unstuck_io
  src/app/atomic_file.cpp
  src/app/csv.cpp
  src/app/detect_log.cpp
  src/app/input_file.cpp
  src/app/journal.cpp
  src/app/results_json.cpp
  src/app/run_lock.cpp
  src/app/scenario_checks.cpp
  src/app/scenario_toml.cpp
  src/app/toml_guard.cpp
)
target_include_directories(unstuck_io PUBLIC src/app)
target_link_libraries(unstuck_io PUBLIC unstuck_core tomlplusplus::tomlplusplus
                                        nlohmann_json::nlohmann_json)

# Figures and report.html: Cairo drawings of recorded trials and results (reads state, never
# simulates inside a drawing).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
add_library(unstuck_render
  src/render/arena_figure.cpp
  src/render/figure.cpp
  src/render/figure_set.cpp
  src/render/path_record.cpp
  src/render/plot.cpp
  src/render/report.cpp
  src/render/timeline_figure.cpp
  src/render/times_figure.cpp
)
target_include_directories(unstuck_render PUBLIC src/render)
target_link_libraries(unstuck_render PUBLIC unstuck_io PkgConfig::CAIRO PRIVATE PkgConfig::PNG)

add_executable(unstuck src/cli/main.cpp src/cli/commands.cpp src/cli/interrupt.cpp
                       src/cli/journaled_run.cpp src/cli/progress.cpp)
target_link_libraries(unstuck PRIVATE unstuck_io CLI11::CLI11)
target_sources(unstuck PRIVATE src/cli/figures.cpp)
target_link_libraries(unstuck PRIVATE unstuck_render)

if(UNSTUCK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UNSTUCK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(UNSTUCK_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
