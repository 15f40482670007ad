add_executable(aquapath-planner main.cpp)
target_link_libraries(aquapath-planner PRIVATE aquapath_dds)
