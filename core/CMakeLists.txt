# aquapath_core: the model, the algorithms, the agents and the simulator. No DDS in here.
file(GLOB AQUAPATH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aquapath_core STATIC ${AQUAPATH_CORE_SOURCES})
target_include_directories(aquapath_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(aquapath_core
  PUBLIC Eigen3::Eigen spdlog::spdlog nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp CGAL::CGAL)
# CGAL is heavy (~12 s, ~700 MB a translation unit): only voronoi_path.cpp includes it.
