# Fuzz targets: one file each, defining LLVMFuzzerTestOneInput. In the `fuzz`
# preset (clang, ARCPILOT_FUZZ=ON) they link libFuzzer and ctest runs each from
# its seed corpus for ARCPILOT_FUZZ_SECONDS (label fuzz); in every other build a
# replay main feeds them their seed corpus once, as a regression test (label unit).
set(ARCPILOT_FUZZ_SECONDS 30 CACHE STRING "seconds each fuzz target runs under ctest")
set(_fuzz ${CMAKE_CURRENT_SOURCE_DIR})

# arcpilot_fuzz_target(NAME SOURCE MAX_LEN LIBS SEEDS...)
function(arcpilot_fuzz_target name src max_len libs)
  set(seeds ${ARGN})
  add_executable(fuzz_${name} ${src})
  target_link_libraries(fuzz_${name} PRIVATE ${libs} arcpilot_warnings)
  if(ARCPILOT_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work/${name})
    file(MAKE_DIRECTORY ${work} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
    add_test(NAME Fuzz.${name}
      COMMAND fuzz_${name} -max_total_time=${ARCPILOT_FUZZ_SECONDS} -max_len=${max_len}
        -dict=${_fuzz}/dict/${name}.dict -print_final_stats=1
        -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}- ${work} ${seeds})
    set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 900)
  else()
    target_sources(fuzz_${name} PRIVATE ${_fuzz}/replay_main.cpp)
    add_test(NAME FuzzReplay.${name} COMMAND fuzz_${name} ${seeds})
    set_tests_properties(FuzzReplay.${name} PROPERTIES LABELS unit)
  endif()
endfunction()

arcpilot_fuzz_target(blob blob_fuzz.cpp 262145 arcpilot_firmware
  ${PROJECT_SOURCE_DIR}/firmware/weights ${_fuzz}/corpus/blob)
arcpilot_fuzz_target(bus bus_fuzz.cpp 8192 "arcpilot_firmware;arcpilot_hal_linux;arcpilot_blob_tools"
  ${_fuzz}/corpus/bus)
arcpilot_fuzz_target(scenario scenario_fuzz.cpp 16384 arcpilot_world
  ${PROJECT_SOURCE_DIR}/sil/scenarios ${_fuzz}/corpus/scenario)
arcpilot_fuzz_target(slcan slcan_fuzz.cpp 4096 arcpilot_hal_slcan
  ${_fuzz}/corpus/slcan)
