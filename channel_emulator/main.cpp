/// aquapath-channel: the channel emulator and time master of a distributed run.

#include <CLI/CLI.hpp>
#include <iostream>

#include "channel_emulator/channel_emulator.h"
#include "core/io/scenario.h"
#include "dds/node_host.h"

int main(int argc, char** argv) {
  aquapath::channel::EmulatorConfig config;
  CLI::App app{"aquapath-channel: forces every underwater frame through the acoustic channel model; the time master"};
  app.add_option("--scenario", config.scenario_path, "scenario YAML")->required()->check(CLI::ExistingFile);
  app.add_option("--algorithm", config.algorithm, "depth | adaptive | voronoi | tanbug | all (default: the scenario's)")
      ->check(CLI::IsMember({"depth", "adaptive", "voronoi", "tanbug", "all"}));
  app.add_option("--run", config.run, "run name: the partition prefix that isolates this run");
  app.add_option("--domain", config.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--out", config.out_dir, "output folder for report.json");
  app.add_option("--step-timeout", config.step_timeout_s, "seconds a node may take to answer a step")
      ->check(CLI::PositiveNumber);
  app.add_option("--startup-timeout", config.startup_timeout_s, "seconds for every node to come up")
      ->check(CLI::PositiveNumber);
  app.add_option("--real-time", config.real_time_scale,
                 "pace the virtual clock: this many simulated seconds per wall second (0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  aquapath::dds::install_stop_handlers();
  try {
    return aquapath::channel::run_emulator(config);
  } catch (const aquapath::core::ScenarioError& e) {
    std::cerr << "aquapath-channel: bad scenario: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "aquapath-channel: " << e.what() << "\n";
    return 1;
  }
}
