/// aquapath-channel: the channel emulator and time master of a distributed run.

#include <CLI/CLI.hpp>
#include <iostream>

#include "channel_emulator/channel_emulator.h"
#include "core/io/scenario.h"
#include "dds/exit_codes.h"
#include "dds/lockstep.h"
#include "dds/node_host.h"

int main(int argc, char** argv) {
  aquapath::channel::EmulatorConfig config;
  CLI::App app{"aquapath-channel: forces every underwater frame through the acoustic channel model; the time master"};
  app.add_option("--scenario", config.scenario_path, "scenario YAML")->required()->check(CLI::ExistingFile);
  app.add_option("--algorithm", config.algorithm, "depth | adaptive | voronoi | tanbug | all (default: the scenario's)")
      ->check(CLI::IsMember({"depth", "adaptive", "voronoi", "tanbug", "all"}));
  app.add_option("--run", config.run, "run name: the prefix of its topics that isolates this run");
  app.add_option("--domain", config.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--out", config.out_dir, "output folder for report.json");
  app.add_option("--step-timeout", config.step_timeout_s, "seconds a node may take to answer a step")
      ->check(CLI::PositiveNumber);
  app.add_option("--startup-timeout", config.startup_timeout_s, "seconds for every node to come up")
      ->check(CLI::PositiveNumber);
  app.add_option("--claim-window", config.claim_window_s,
                 "seconds to look for another emulator of the same run on the domain before starting")
      ->check(CLI::PositiveNumber);
  app.add_option("--real-time", config.real_time_scale,
                 "pace the virtual clock: this many simulated seconds per wall second (0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--kill", config.kills,
                 "NODE@T: kill that node's process (a sensor id, or robot) at simulated time T s, as a crash fault");
  app.add_option(
      "--restart", config.restarts,
      "SENSOR@T: start that sensor's process again at simulated time T s (after its crash), as a restart fault");
  app.add_option("--respawn", config.respawn_fifo,
                 "pipe on which to ask for a crashed sensor's process to be started again (deploy/run.sh makes it)");
  bool one_at_a_time = false;
  app.add_flag("--no-lookahead", one_at_a_time,
               "step one node at a time instead of in lookahead windows (for comparison; same results)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option exits 2 (exit_codes.h), not CLI11's own numbers.
    return app.exit(e) == 0 ? 0 : aquapath::dds::exit_code::kBadInput;
  }
  config.lookahead = !one_at_a_time;
  namespace code = aquapath::dds::exit_code;
  const std::atomic<bool>& stop = aquapath::dds::install_stop_handlers();
  try {
    return aquapath::channel::run_emulator(config, stop);
  } catch (const aquapath::core::ScenarioError& e) {
    std::cerr << "aquapath-channel: bad scenario: " << e.what() << "\n";
    return code::kBadInput;
  } catch (const aquapath::dds::RunCollision& e) {
    std::cerr << "aquapath-channel: refused: " << e.what() << "\n";
    return code::kRunCollision;
  } catch (const std::exception& e) {
    std::cerr << "aquapath-channel: " << e.what() << "\n";
    return code::kError;
  }
}
