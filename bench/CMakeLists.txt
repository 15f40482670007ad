add_executable(aquapath-bench bench_core.cpp)
target_link_libraries(aquapath-bench PRIVATE aquapath_run aquapath_idl benchmark::benchmark)
