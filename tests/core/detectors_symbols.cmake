# Fails if the detectors library (unstuck::detectors) defines or references a symbol of the
# simulation core: its archive must build from the detectors' own sources and headers, so that
# an installed user of the detectors alone links nothing of the forager.
# Usage: cmake -DNM=nm -DDETECTORS=libunstuck_detectors.a -DCORE=libunstuck_core.a -P this file
cmake_minimum_required(VERSION 3.25)
foreach(var NM DETECTORS CORE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "detectors_symbols.cmake: -D${var}=... is required")
  endif()
endforeach()

# Every symbol an archive defines (T, D, B, R, W, V ...: anything nm lists with an address) or
# references (U), demangled, as "kind name" lines.
function(archive_symbols archive out_defined out_undefined)
  execute_process(COMMAND "${NM}" -C -P "${archive}" OUTPUT_VARIABLE listing
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} ${archive} failed: ${err}")
  endif()
  string(REPLACE ";" "\\;" listing "${listing}")
  string(REPLACE "\n" ";" lines "${listing}")
  set(defined "")
  set(undefined "")
  foreach(line IN LISTS lines)
    # nm -P: "name type value size" for a symbol with an address, "name U" for a reference (w, v:
    # weak ones); an archive's member headers end with ':'.
    if(line MATCHES "^(.+) [Uwv] *$")
      list(APPEND undefined "${CMAKE_MATCH_1}")
    elseif(line MATCHES "^(.+) [A-Za-z] +[0-9a-fA-F]+ +[0-9a-fA-F]+ *$")
      list(APPEND defined "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  set(${out_defined} "${defined}" PARENT_SCOPE)
  set(${out_undefined} "${undefined}" PARENT_SCOPE)
endfunction()

archive_symbols("${DETECTORS}" det_defined det_undefined)
archive_symbols("${CORE}" core_defined core_undefined)
list(LENGTH det_defined n_defined)
if(n_defined EQUAL 0)
  message(FATAL_ERROR "${DETECTORS}: nm lists no symbol (not an archive of objects?)")
endif()

# The core's own symbols: what libunstuck_core defines in namespace unstuck, one per line of a
# text searched below (a symbol the detectors library defines itself, such as a template
# instance both emit, is no one's).
set(core_own "\n")
foreach(name IN LISTS core_defined)
  if(name MATCHES "unstuck::")
    string(APPEND core_own "${name}\n")
  endif()
endforeach()

# Names of the core (types and free functions of its headers), which no detectors symbol may
# carry, defined or referenced: the forager, its network, geometry, random stream, maths,
# scenarios, trials and experiments, and the lane types of the forager's batches.
set(core_names
  "ForagerModel" "ForagerState" "BasicForagerState" "ForagerBatch" "Scenario" "Ctrnn"
  "CtrnnState" "Segment" "PreparedSolids" "Vec2" "Rng" "xoshiro256ss" "portable_sin_cos"
  "portable_log1p" "portable_math_detail" "unstuck::fire" "Condition" "run_trial"
  "run_experiment" "ExperimentConfig" "AgentFieldTypes" "VectorLanes" "LaneState"
  "unstuck::reachab")
set(problems "")
foreach(name IN LISTS det_defined det_undefined)
  foreach(core IN LISTS core_names)
    string(FIND "${name}" "${core}" at)
    if(NOT at EQUAL -1)
      list(APPEND problems "${name} (names ${core})")
    endif()
  endforeach()
endforeach()
foreach(name IN LISTS det_undefined)
  if(NOT name IN_LIST det_defined)
    string(FIND "${core_own}" "\n${name}\n" at)
    if(NOT at EQUAL -1)
      list(APPEND problems "${name} (referenced, defined by the core)")
    endif()
  endif()
endforeach()
if(problems)
  list(REMOVE_DUPLICATES problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "${DETECTORS} has symbols of the core:\n  ${text}")
endif()
list(LENGTH det_undefined n_undefined)
message(STATUS "${DETECTORS}: ${n_defined} defined, ${n_undefined} referenced symbols, none of the core")
