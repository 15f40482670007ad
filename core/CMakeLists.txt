# core/: pure C++17, no middleware. One library per concern, each linking only the layers below
# it (docs/architecture.md), so that a wrong-way dependency does not build:
#
#   geometry  <-  model  <-  planners
#   geometry  <-  net
#   model, planners, net  <-  protocols
#   model, planners, net  <-  io
#   io, protocols  <-  run
#   run  <-  study
#
# tests/layering.cmake checks the #include lines against the same table.

# Points and distances in the vertical slice: the one thing every layer shares.
add_library(aquapath_geometry INTERFACE)
# Installed (cmake/install.cmake): the headers under include/aquapath, as core/... there too.
target_include_directories(aquapath_geometry INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/aquapath>)

# The sensing model: water column, covariance, posterior error, objectives, layouts, Alg. 1/4.
add_library(aquapath_model STATIC
  model/adaptive.cpp model/covariance.cpp model/layout.cpp model/objective.cpp
  model/parallel.cpp model/path_sampling.cpp model/posterior.cpp model/water_column.cpp)
target_link_libraries(aquapath_model PUBLIC aquapath_geometry Eigen3::Eigen)

# The robot path planners. CGAL is heavy (~12 s, ~700 MB a translation unit): only
# voronoi_path.cpp includes it, and nothing outside this target sees it.
add_library(aquapath_planners STATIC planners/voronoi_path.cpp planners/tanbug_path.cpp)
target_link_libraries(aquapath_planners PUBLIC aquapath_model PRIVATE CGAL::CGAL)

# The acoustic network: frames, the agent interface, channel model, ledger, simulator, remote proxy.
add_library(aquapath_net STATIC net/channel.cpp net/codec.cpp net/ledger.cpp net/netsim.cpp net/remote.cpp)
target_link_libraries(aquapath_net PUBLIC aquapath_geometry)

# The three algorithms as protocols: the sensor, robot and planner agents.
add_library(aquapath_protocols STATIC
  protocols/network_plan.cpp protocols/sensor_agent.cpp protocols/robot_agent.cpp protocols/voronoi_robot.cpp
  protocols/tanbug_robot.cpp protocols/adaptive_robot.cpp protocols/planner_agent.cpp protocols/parallel_sensor_agent.cpp)
target_link_libraries(aquapath_protocols PUBLIC aquapath_model aquapath_planners aquapath_net)

# File formats: scenarios in, reports, outputs and figures out.
add_library(aquapath_io STATIC io/scenario.cpp io/report.cpp io/outputs.cpp io/figures.cpp io/ledger_json.cpp)
target_link_libraries(aquapath_io PUBLIC aquapath_model aquapath_planners aquapath_net nlohmann_json::nlohmann_json PRIVATE yaml-cpp)

# The runners: reference mode on the model, network mode over the simulated channel.
add_library(aquapath_run STATIC run/runner.cpp run/network_runner.cpp run/roles.cpp)
target_link_libraries(aquapath_run PUBLIC aquapath_io aquapath_protocols)

# Studies over many runs: sweeps over random layouts and key grids, chapter 5's experiments, the
# reproduction page and its charts.
add_library(aquapath_study STATIC study/stats.cpp study/plots.cpp study/sweep.cpp study/experiments.cpp
  study/reproduce_page.cpp)
target_link_libraries(aquapath_study PUBLIC aquapath_run Threads::Threads)

# Each of these compiles as one translation unit: the split into files is for readers, and one
# unit per library keeps a clean build (CI) as fast as the single core library it replaced.
set_target_properties(aquapath_model aquapath_net aquapath_protocols aquapath_run PROPERTIES UNITY_BUILD ON)
# The simulator's private types live in an anonymous namespace, which GCC's -Wsubobject-linkage
# flags once the file is included into a unity source: it compiles on its own.
set_source_files_properties(net/netsim.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
