# The live page's WebAssembly module (src/wasm/live_api.cpp, docs/viewer.md): the simulation core
# and the scenario reader compiled by Emscripten into one JavaScript file with the WebAssembly
# inline (SINGLE_FILE, base64), which `unstuck view --live` embeds in its page. A project of its
# own, configured with Emscripten's toolchain file by the main build when UNSTUCK_WASM is on
# (CMakeLists.txt, ExternalProject), so that Ninja rebuilds only the objects that changed.
# Debian 12's Emscripten 3.1.6 (Clang 14 and its libc++) lacks std::bit_cast and floating-point
# std::to_chars, which compat.hpp, included first in every file here, gives.
cmake_minimum_required(VERSION 3.25)
project(unstuck_wasm LANGUAGES CXX)
if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "src/wasm is built with Emscripten (emcmake, or the toolchain file)")
endif()
set(UNSTUCK_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# toml++ (Debian's libtomlplusplus-dev, header-only here) from the system's include directory,
# without the rest of /usr/include (glibc's headers are not Emscripten's libc's).
set(TOML_DIR "/usr/include" CACHE PATH "the directory holding toml++/toml.h")
if(NOT EXISTS ${TOML_DIR}/toml++/toml.h)
  message(FATAL_ERROR "no toml++/toml.h in ${TOML_DIR} (apt-get install libtomlplusplus-dev)")
endif()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/toml-include)
file(CREATE_LINK ${TOML_DIR}/toml++ ${CMAKE_CURRENT_BINARY_DIR}/toml-include/toml++ SYMBOLIC)

# The core but stats.cpp (Boost's distributions: the experiment's tests, not a trial; Boost is
# not in Emscripten's sysroot) and the x86 instruction-set files (the portable lanes build).
file(GLOB core_sources ${UNSTUCK_ROOT}/src/core/*.cpp)
list(FILTER core_sources EXCLUDE REGEX "/(stats|step_avx2|step_avx512)\\.cpp$")
add_executable(unstuck_live ${core_sources}
  ${UNSTUCK_ROOT}/src/app/input_file.cpp
  ${UNSTUCK_ROOT}/src/app/scenario_toml.cpp
  ${UNSTUCK_ROOT}/src/app/toml_guard.cpp
  live_api.cpp)
set_target_properties(unstuck_live PROPERTIES SUFFIX ".js")
target_include_directories(unstuck_live PRIVATE ${UNSTUCK_ROOT}/include ${UNSTUCK_ROOT}/src/core
                           ${UNSTUCK_ROOT}/src/app ${CMAKE_CURRENT_BINARY_DIR}/toml-include)
# No FMA contraction, as every native target (the same bits); exceptions on (Emscripten ignores
# them by default, and the scenario's errors are exceptions).
target_compile_options(unstuck_live PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/compat.hpp
                       -ffp-contract=off -fexceptions)
set_source_files_properties(live_api.cpp PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Werror")
target_compile_definitions(unstuck_live PRIVATE TOML_HEADER_ONLY=1)
set(exports _malloc _free _unstuck_live_model _unstuck_live_start _unstuck_live_advance
    _unstuck_live_state _unstuck_live_record _unstuck_live_record_count _unstuck_live_patches
    _unstuck_live_patch_count _unstuck_live_scenario _unstuck_live_conditions _unstuck_live_error)
list(JOIN exports "," exports_list)
target_link_options(unstuck_live PRIVATE -fexceptions -sSINGLE_FILE=1 -sMODULARIZE=1
  -sEXPORT_NAME=createUnstuckLive -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=web,node
  -sEXPORTED_FUNCTIONS=${exports_list}
  "-sEXPORTED_RUNTIME_METHODS=ccall,UTF8ToString,stringToUTF8,lengthBytesUTF8")
