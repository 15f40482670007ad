# A project that uses an installed aquapath (ctest -R install.prefix builds it against the
# temporary prefix): find_package(aquapath) and one of its core libraries.
cmake_minimum_required(VERSION 3.20)
project(aquapath_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(aquapath 0.1 REQUIRED)
add_executable(consumer main.cpp)
# The acoustic channel: light to compile (no Eigen, no CGAL), enough to prove headers and library.
target_link_libraries(consumer PRIVATE aquapath::net)
