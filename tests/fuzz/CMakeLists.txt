# libFuzzer targets (clang, -DAQUAPATH_FUZZ=ON: the whole tree is then built with ASan, UBSan
# and the fuzzer's coverage instrumentation). tests/fuzz/run.sh runs each for a bounded time
# from its corpus in tests/fuzz/corpus/<target>/; deploy/fuzz.sh builds and runs them.
function(aquapath_fuzzer name src)
  add_executable(${name} ${src})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()
aquapath_fuzzer(fuzz_scenario fuzz_scenario.cpp aquapath_io)
aquapath_fuzzer(fuzz_wire fuzz_wire.cpp aquapath_idl)
foreach(role sensor:0 robot:1 planner:2)
  string(REPLACE ":" ";" pair "${role}")
  list(GET pair 0 name)
  list(GET pair 1 index)
  aquapath_fuzzer(fuzz_${name} fuzz_agent.cpp aquapath_run aquapath_idl)
  target_compile_definitions(fuzz_${name} PRIVATE AQUAPATH_FUZZ_ROLE=${index})
endforeach()
# Records the agent and wire seed corpora from an in-process run (tests/fuzz/run.sh --seed).
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE aquapath_run aquapath_idl)
