cmake_minimum_required(VERSION 3.25)
project(unstuck VERSION 0.1.0 LANGUAGES CXX)

option(UNSTUCK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(UNSTUCK_BUILD_BENCH "Build the Google Benchmark suite" OFF)
option(UNSTUCK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UNSTUCK_WERROR "Treat warnings as errors" OFF)
option(UNSTUCK_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
# The command line with its file formats and figures (toml++, JSON, CLI11, Cairo). The Python
# package (pyproject.toml) turns it off and UNSTUCK_BUILD_PYTHON on: its wheel needs none of them.
option(UNSTUCK_BUILD_CLI "Build the unstuck command, its file formats and its figures" ON)
option(UNSTUCK_BUILD_PYTHON "Build the Python extension of the unstuck package (src/python)" OFF)
# The live page (`unstuck view --live`): the core compiled to WebAssembly by Emscripten (em++,
# Debian's emscripten package) and embedded into the CLI. Off: `view --live` says how to get it.
option(UNSTUCK_WASM "Build the live page's WebAssembly module (needs em++) into unstuck view --live" OFF)
if(NOT UNSTUCK_BUILD_CLI AND (UNSTUCK_BUILD_TESTS OR UNSTUCK_BUILD_BENCH OR UNSTUCK_BUILD_FUZZ))
  message(FATAL_ERROR "the tests, benchmarks and fuzzers need UNSTUCK_BUILD_CLI=ON")
endif()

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
# Boost.Math's distributions (header-only; Debian's libboost-dev) for the statistics' p-values.
find_package(Boost 1.74 REQUIRED)
# The I/O library's dependencies (src/app: toml++, nlohmann's JSON), for the command line and the
# Python extension; the command line alone needs CLI11 (not indented, to keep merges simple).
if(UNSTUCK_BUILD_CLI OR UNSTUCK_BUILD_PYTHON)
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
if(NOT UNSTUCK_BUILD_CLI)
  # The Python extension alone: toml++ as a header library, so that the wheel depends on no
  # shared library of it (nlohmann's JSON is header-only anyway).
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_COMPILE_OPTIONS -DTOML_HEADER_ONLY=1)
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
find_package(nlohmann_json REQUIRED)
endif()
if(UNSTUCK_BUILD_CLI)
find_package(CLI11 REQUIRED)
endif()

# The public headers, installed with the package (below). The detectors' own headers are the
# unstuck::detectors library's; every other public header belongs to unstuck::core.
set(UNSTUCK_DETECTORS_HEADERS
  include/unstuck/detector_bank.hpp
  include/unstuck/detectors.hpp
  include/unstuck/error.hpp
  include/unstuck/fit.hpp
)
set(UNSTUCK_CORE_HEADERS
  include/unstuck/conditions.hpp
  include/unstuck/arena_families.hpp
  include/unstuck/benchmark.hpp
  include/unstuck/ctrnn.hpp
  include/unstuck/evaluation.hpp
  include/unstuck/experiment.hpp
  include/unstuck/forager.hpp
  include/unstuck/geometry.hpp
  include/unstuck/portable_math.hpp
  include/unstuck/random.hpp
  include/unstuck/reachability.hpp
  include/unstuck/scale.hpp
  include/unstuck/stats.hpp
  include/unstuck/trial.hpp
)

# The detectors and the gate alone, for any agent's sensor stream, one agent or a bank of them
# (DetectorBank, whose loops are compiled for several instruction sets, the CPU choosing at load
# time): no simulation, no threads. unstuck_options (warnings, no FMA contraction) applies to the
# build tree only; an installed consumer compiles with its own flags.
add_library(unstuck_detectors
  src/core/detector_bank.cpp
  src/core/detectors.cpp
  src/core/error.cpp
  src/core/fit.cpp
)
target_sources(unstuck_detectors PUBLIC FILE_SET HEADERS BASE_DIRS include
               FILES ${UNSTUCK_DETECTORS_HEADERS})
target_compile_features(unstuck_detectors PUBLIC cxx_std_20)
target_link_libraries(unstuck_detectors PUBLIC $<BUILD_INTERFACE:unstuck_options>)
set_target_properties(unstuck_detectors PROPERTIES EXPORT_NAME detectors)
add_library(unstuck::detectors ALIAS unstuck_detectors)
# GCC 12 at -O0 (Debug, and so the sanitizer build) stops with an internal compiler error
# ("in convert_move, at expr.cc:220") on the implicit copy of the bank's detector states, whose
# fields are 256- and 512-bit vectors; -O1 compiles it. Optimisation levels change no bits here
# (no FMA contraction, no fast-math).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(src/core/detector_bank.cpp PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Debug>:-O1>)
endif()

# The simulation core: no files, terminal or graphics.
add_library(unstuck_core
  src/core/conditions.cpp
  src/core/arena_families.cpp
  src/core/benchmark.cpp
  src/core/ctrnn.cpp
  src/core/evaluation.cpp
  src/core/experiment.cpp
  src/core/forager.cpp
  src/core/forager_batch.cpp
  src/core/policy_batch.cpp
  src/core/geometry.cpp
  src/core/paper_scenario.cpp
  src/core/reachability.cpp
  src/core/stats.cpp
  src/core/step_avx2.cpp
  src/core/step_avx512.cpp
  src/core/step_portable.cpp
  src/core/step_scalar.cpp
  src/core/trial.cpp
)
target_include_directories(unstuck_core PRIVATE src/core)
# The portable lanes pass 256- and 512-bit vectors between the always-inlined functions of one
# file, compiled for the baseline instruction set; GCC notes that their ABI would differ with AVX.
set_source_files_properties(src/core/step_portable.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
target_sources(unstuck_core PUBLIC FILE_SET HEADERS BASE_DIRS include
               FILES ${UNSTUCK_CORE_HEADERS})
target_link_libraries(unstuck_core PUBLIC unstuck_detectors $<BUILD_INTERFACE:unstuck_options>
                                          Threads::Threads)
# Only stats.cpp includes Boost, so neither the installed headers nor a consumer need it.
target_link_libraries(unstuck_core PRIVATE $<BUILD_INTERFACE:Boost::headers>)
set_target_properties(unstuck_core PROPERTIES EXPORT_NAME core)
add_library(unstuck::core ALIAS unstuck_core)

# Files in and out, for the command line and the Python extension (not installed: built into
# both, hence STATIC): scenario TOML, results JSON, CSV traces and sensor logs. No CLI11.
if(UNSTUCK_BUILD_CLI OR UNSTUCK_BUILD_PYTHON)
add_library(unstuck_io STATIC
  src/app/atomic_file.cpp
  src/app/benchmark_json.cpp
  src/app/benchmark_setup.cpp
  src/app/csv.cpp
  src/app/detect_log.cpp
  src/app/evaluation_json.cpp
  src/app/experiment_options.cpp
  src/app/input_file.cpp
  src/app/journal.cpp
  src/app/output_paths.cpp
  src/app/results_json.cpp
  src/app/run_lock.cpp
  src/app/scenario_checks.cpp
  src/app/scenario_toml.cpp
  src/app/toml_guard.cpp
  src/app/trace_columns.cpp
)
target_include_directories(unstuck_io PUBLIC src/app)
target_link_libraries(unstuck_io PUBLIC unstuck_core tomlplusplus::tomlplusplus
                                        nlohmann_json::nlohmann_json)
endif()

# From here to the matching endif() the command line's figures and program (not indented, to
# keep merges simple).
if(UNSTUCK_BUILD_CLI)

# Figures and report.html: Cairo drawings of recorded trials and results (reads state, never
# simulates inside a drawing).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
add_library(unstuck_render STATIC
  src/render/arena_figure.cpp
  src/render/benchmark_report.cpp
  src/render/condition_text.cpp
  src/render/evaluate_figure.cpp
  src/render/figure.cpp
  src/render/figure_set.cpp
  src/render/path_record.cpp
  src/render/plot.cpp
  src/render/report.cpp
  src/render/timeline_figure.cpp
  src/render/times_figure.cpp
)
target_include_directories(unstuck_render PUBLIC src/render)
# Replays (unstuck view): the page writer and its inline player script.
target_sources(unstuck_render PRIVATE src/render/replay.cpp src/render/replay_player.cpp)
# The live page (unstuck view --live): its writer and its script, around the embedded module.
target_sources(unstuck_render PRIVATE src/render/live_page.cpp src/render/live_player.cpp)
if(UNSTUCK_SANITIZE)
  # figure.cpp's LeakSanitizer suppressions (Fontconfig's process-lifetime caches) in every
  # binary that links the renderer, whether or not it calls into figure.cpp itself.
  target_link_options(unstuck_render INTERFACE -Wl,--undefined=__lsan_default_suppressions)
endif()
target_link_libraries(unstuck_render PUBLIC unstuck_io PkgConfig::CAIRO PRIVATE PkgConfig::PNG)

add_executable(unstuck src/cli/main.cpp src/cli/commands.cpp src/cli/interrupt.cpp
                       src/cli/journaled_run.cpp src/cli/progress.cpp src/cli/evaluate.cpp
                       src/cli/benchmark.cpp)
target_link_libraries(unstuck PRIVATE unstuck_io CLI11::CLI11)
target_sources(unstuck PRIVATE src/cli/figures.cpp)
target_sources(unstuck PRIVATE src/cli/view.cpp)
target_link_libraries(unstuck PRIVATE unstuck_render)
# The live page's module (src/wasm): with UNSTUCK_WASM, a project of its own built with
# Emscripten's toolchain (its objects rebuilt as they change, ccache applying if the launcher is
# set), then its JavaScript embedded into the CLI as a generated source; without it, a
# definition that returns null, and `view --live` exits 2 saying how to build it.
if(UNSTUCK_WASM)
  find_program(UNSTUCK_EMCMAKE emcmake REQUIRED)
  include(ExternalProject)
  set(UNSTUCK_WASM_DIR ${CMAKE_CURRENT_BINARY_DIR}/wasm)
  set(UNSTUCK_WASM_JS ${UNSTUCK_WASM_DIR}/unstuck_live.js)
  # Emscripten's JavaScript optimizer needs acorn, which Debian ships in /usr/share/nodejs.
  set(UNSTUCK_EM_ENV ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs)
  set(UNSTUCK_WASM_LAUNCHER "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(UNSTUCK_WASM_LAUNCHER -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  ExternalProject_Add(unstuck_wasm
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/wasm
    BINARY_DIR ${UNSTUCK_WASM_DIR}
    CONFIGURE_COMMAND ${UNSTUCK_EM_ENV} ${UNSTUCK_EMCMAKE} ${CMAKE_COMMAND}
      -S ${CMAKE_CURRENT_SOURCE_DIR}/src/wasm -B ${UNSTUCK_WASM_DIR} -G ${CMAKE_GENERATOR}
      -DCMAKE_BUILD_TYPE=Release ${UNSTUCK_WASM_LAUNCHER}
    BUILD_COMMAND ${UNSTUCK_EM_ENV} ${CMAKE_COMMAND} --build ${UNSTUCK_WASM_DIR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${UNSTUCK_WASM_JS}
    USES_TERMINAL_BUILD ON)
  set(UNSTUCK_LIVE_MODULE_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/live_module.cpp)
  add_custom_command(OUTPUT ${UNSTUCK_LIVE_MODULE_CPP}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${UNSTUCK_WASM_JS} -DOUTPUT=${UNSTUCK_LIVE_MODULE_CPP}
            -DFUNCTION=live_module_js -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${UNSTUCK_WASM_JS} unstuck_wasm ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding the live page's WebAssembly module")
  target_sources(unstuck_render PRIVATE ${UNSTUCK_LIVE_MODULE_CPP})
else()
  target_sources(unstuck_render PRIVATE src/render/live_module_none.cpp)
endif()
endif()  # UNSTUCK_BUILD_CLI

# The package: `cmake --install BUILD --prefix P` puts the headers, the two core libraries, the
# `unstuck` program and unstuckConfig.cmake under P; `find_package(unstuck CONFIG)` then gives
# unstuck::detectors and unstuck::core (README, "Using the detectors in your own agent").
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(UNSTUCK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/unstuck)
install(TARGETS unstuck_detectors unstuck_core EXPORT unstuckTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(UNSTUCK_BUILD_CLI)
  install(TARGETS unstuck RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT unstuckTargets NAMESPACE unstuck:: DESTINATION ${UNSTUCK_CMAKE_DIR})
configure_package_config_file(cmake/unstuckConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/unstuckConfig.cmake
                              INSTALL_DESTINATION ${UNSTUCK_CMAKE_DIR})
# 0.x: a new minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/unstuckConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/unstuckConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/unstuckConfigVersion.cmake
        DESTINATION ${UNSTUCK_CMAKE_DIR})

if(UNSTUCK_BUILD_PYTHON)
  add_subdirectory(src/python)
endif()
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
