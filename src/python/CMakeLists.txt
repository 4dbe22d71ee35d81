# The Python extension unstuck._unstuck (nanobind), installed into the wheel by scikit-build-core
# (pyproject.toml) beside the pure-Python package in python/unstuck, with its typing stub: the
# install component "python", the only one the wheel takes (not the C++ package's headers and
# libraries).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# nanobind of that interpreter (asked every time, so that a build directory reused with another
# venv does not keep the first one's).
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_cmake_dir
                RESULT_VARIABLE nanobind_found)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "UNSTUCK_BUILD_PYTHON needs nanobind for ${Python_EXECUTABLE} "
                      "(pip install nanobind, or build with pip install .)")
endif()
set(nanobind_DIR "${nanobind_cmake_dir}" CACHE PATH "nanobind's CMake directory" FORCE)
find_package(nanobind CONFIG REQUIRED)

# Scenario files and --set (scenario_toml.cpp) and results.json (results_json.cpp) are the
# command line's own code, compiled into the extension too; so it needs toml++ and nlohmann's
# JSON (both header libraries here: the wheel then depends on no shared library of theirs).
if(NOT UNSTUCK_BUILD_CLI)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json REQUIRED)
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_COMPILE_OPTIONS -DTOML_HEADER_ONLY=1)
  set_property(TARGET tomlplusplus::tomlplusplus PROPERTY INTERFACE_LINK_LIBRARIES "")
endif()
set(app_dir "${PROJECT_SOURCE_DIR}/src/app")

# The detectors and the simulation core are compiled into the extension position-independent
# (they are static libraries of the rest of the build).
set_target_properties(unstuck_detectors unstuck_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
nanobind_add_module(_unstuck NB_STATIC detectors_binding.cpp simulation_binding.cpp
                    gym_binding.cpp)
target_link_libraries(_unstuck PRIVATE unstuck_detectors unstuck_core)
target_sources(_unstuck PRIVATE ${app_dir}/input_file.cpp ${app_dir}/results_json.cpp
                                ${app_dir}/scenario_toml.cpp ${app_dir}/toml_guard.cpp)
target_include_directories(_unstuck PRIVATE ${app_dir})
target_link_libraries(_unstuck PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# gym_binding.cpp steps ForagerBatch (src/core/forager_batch.hpp, internal to the core).
target_include_directories(_unstuck PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
install(TARGETS _unstuck LIBRARY DESTINATION unstuck COMPONENT python)

# The .pyi stub from the compiled module's signatures and docstrings (nanobind's stubgen).
# INCLUDE_PRIVATE: stubgen counts a name ending in "_" as private, and DetectorParams.lambda_ is
# public (lambda is a Python keyword); the module's own private names (_ForagerEnvs, ...) come
# along.
nanobind_add_stub(_unstuck_stub MODULE _unstuck OUTPUT _unstuck.pyi INCLUDE_PRIVATE
                  PYTHON_PATH $<TARGET_FILE_DIR:_unstuck> DEPENDS _unstuck)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_unstuck.pyi DESTINATION unstuck COMPONENT python)

# render_mode="rgb_array" of the forager's environments (gym_binding.cpp): the figures' arena and
# path drawing (src/render), where Cairo is installed; without it the extension builds and its
# environments do not render.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(UNSTUCK_PY_CAIRO QUIET IMPORTED_TARGET cairo)
endif()
if(UNSTUCK_PY_CAIRO_FOUND)
  add_library(unstuck_py_render STATIC
    ${PROJECT_SOURCE_DIR}/src/render/arena_figure.cpp ${PROJECT_SOURCE_DIR}/src/render/plot.cpp
    ${PROJECT_SOURCE_DIR}/src/render/path_record.cpp ${PROJECT_SOURCE_DIR}/src/app/csv.cpp
    ${PROJECT_SOURCE_DIR}/src/app/input_file.cpp)
  set_target_properties(unstuck_py_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(unstuck_py_render PUBLIC ${PROJECT_SOURCE_DIR}/src/render
                                                      ${PROJECT_SOURCE_DIR}/src/app)
  target_link_libraries(unstuck_py_render PUBLIC unstuck_core PkgConfig::UNSTUCK_PY_CAIRO)
  target_link_libraries(_unstuck PRIVATE unstuck_py_render)
  target_compile_definitions(_unstuck PRIVATE UNSTUCK_PYTHON_RENDER=1)
endif()
