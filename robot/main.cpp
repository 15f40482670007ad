/// aquapath-robot: the robot (follows a plan, runs TANBUG_PATH on board, visits the waypoints handed to it) as a DDS
/// participant.

#include "dds/node_host.h"

int main(int argc, char** argv) {
  return aquapath::dds::node_process_main(argc, argv, aquapath::core::Role::kRobot,
                                          "aquapath-robot: the robot (follows a plan, runs TANBUG_PATH on board, "
                                          "visits the waypoints handed to it) as a DDS participant");
}
