add_executable(aquapath-sim main.cpp)
target_link_libraries(aquapath-sim PRIVATE aquapath_study aquapath_idl CLI11::CLI11 spdlog::spdlog)
# Installed, it finds its data from its own path: <prefix>/bin/.. + this (cmake/install.cmake).
target_compile_definitions(aquapath-sim PRIVATE AQUAPATH_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}/aquapath")
