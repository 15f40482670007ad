add_executable(aquapath-channel main.cpp channel_emulator.cpp)
target_link_libraries(aquapath-channel PRIVATE aquapath_dds)
