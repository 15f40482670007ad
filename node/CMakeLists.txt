add_executable(aquapath-node main.cpp)
target_link_libraries(aquapath-node PRIVATE aquapath_dds)
