/// aquapath-robot: the robot (follows a plan, runs TANBUG_PATH on board, visits the waypoints handed to it) as a DDS participant

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

#include "dds/node_host.h"

int main(int argc, char** argv) {
  aquapath::dds::NodeProcessConfig config;
  config.role = aquapath::dds::Role::kRobot;
  CLI::App app{"aquapath-robot: the robot (follows a plan, runs TANBUG_PATH on board, visits the waypoints handed to it) as a DDS participant"};
  app.add_option("--scenario", config.scenario_path, "scenario YAML (the same file the channel emulator reads)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("--run", config.run, "run name: the partition prefix that isolates this run");
  app.add_option("--domain", config.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--idle-timeout", config.idle_timeout_s, "seconds of silence from the emulator before giving up")
      ->check(CLI::PositiveNumber);

  CLI11_PARSE(app, argc, argv);
  try {

    return aquapath::dds::run_node_process(config, aquapath::dds::install_stop_handlers());
  } catch (const std::exception& e) {
    std::cerr << "aquapath-robot: " << e.what() << "\n";
    return 1;
  }
}
