/// aquapath-node: one or several sensor nodes (depth controller, ADAPTIVE share, the robot's guide) as a DDS
/// participant.

#include "dds/node_host.h"

int main(int argc, char** argv) {
  return aquapath::dds::node_process_main(argc, argv, aquapath::core::Role::kSensor,
                                          "aquapath-node: one or several sensor nodes (depth controller, ADAPTIVE "
                                          "share, the robot's guide) as a DDS participant");
}
