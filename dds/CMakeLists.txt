# aquapath_dds: the participant, topics and QoS, and the lock-step link between the channel
# emulator and the node processes.
add_library(aquapath_dds STATIC participant.cpp lockstep.cpp node_host.cpp)
target_include_directories(aquapath_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(aquapath_dds PUBLIC aquapath_idl aquapath_run fastrtps fastcdr CLI11::CLI11 spdlog::spdlog)
