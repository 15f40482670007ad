/// aquapath-planner: the central planner at the shore (VORONOI_PATH from the reported positions) as a DDS participant.

#include "dds/node_host.h"

int main(int argc, char** argv) {
  return aquapath::dds::node_process_main(argc, argv, aquapath::core::Role::kPlanner,
                                          "aquapath-planner: the central planner at the shore (VORONOI_PATH from the "
                                          "reported positions) as a DDS participant");
}
