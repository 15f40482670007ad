add_executable(aquapath-sim main.cpp)
target_link_libraries(aquapath-sim PRIVATE aquapath_study aquapath_idl CLI11::CLI11 spdlog::spdlog)
