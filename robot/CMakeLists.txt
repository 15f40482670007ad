add_executable(aquapath-robot main.cpp)
target_link_libraries(aquapath-robot PRIVATE aquapath_dds)
