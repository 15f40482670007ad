#pragma once
/// aquapath-channel: the bridge every underwater frame crosses, and the time master. It runs the
/// core NetworkSimulator (the acoustic channel model and the ledger) with a RemoteAgent for each
/// node process, advancing the virtual clock one event at a time once the node concerned has
/// answered (conservative lock-step: deterministic, as fast as the processes answer).

#include <atomic>
#include <string>
#include <vector>

#include "core/io/scenario.h"

namespace aquapath::channel {

/// The emulator's configuration, parsed and checked once in main.
struct EmulatorConfig {
  std::string scenario_path;
  std::string algorithm;  ///< empty: the scenario's
  std::string run = "aquapath";
  int domain = 0;
  std::string out_dir = "out";
  double step_timeout_s = 30.0;      ///< a node that does not answer a step this long is gone
  double startup_timeout_s = 120.0;  ///< for every process to come up (discovery)
  double report_timeout_s = 30.0;
  /// How long discovery may take to show another emulator of the same run: more than Fast DDS'
  /// participant announcement period (3 s), after which every live participant has been heard.
  double claim_window_s = 3.5;
  /// Step the nodes in lookahead windows (core/net/remote.h StepWindows); false: one at a time.
  bool lookahead = true;
  double real_time_scale =
      0.0;  ///< 0: virtual clock (as fast as the nodes answer); s > 0: s simulated seconds per wall second
  /// `--kill NODE@T`: a sensor id (or `robot`) whose process is killed at simulated time T, as the
  /// scenario entry {kind: crash, sensor: NODE, at_s: T} (docs/faults.md).
  std::vector<std::string> kills;
  /// `--restart NODE@T`: a sensor whose process is started again at simulated time T, as the
  /// scenario entry {kind: restart, sensor: NODE, at_s: T} (after a crash or kill of it).
  std::vector<std::string> restarts;
  /// `--respawn FIFO`: where the emulator asks for a crashed sensor's process to be started again
  /// (deploy/run.sh reads it: a line "SENSOR_ID"). Empty: the emulator only says so in its log, and
  /// waits for a process started by hand (`aquapath-node --sensors ID --respawned ...`).
  std::string respawn_fifo;
};

/// The crash faults of `--kill NODE@T` options, checked against the scenario's nodes; throws
/// core::ScenarioError naming the option.
std::vector<core::NodeFault> kill_faults(const std::vector<std::string>& kills, const core::Scenario& scenario);

/// The restart faults of `--restart NODE@T` options (sensors only), each after a crash of that
/// sensor in `faults` (the scenario's and the kills') with no restart between, as the scenario's
/// parser asks of a restart entry; throws core::ScenarioError naming the option.
std::vector<core::NodeFault> restart_faults(const std::vector<std::string>& restarts, const core::Scenario& scenario,
                                            const std::vector<core::NodeFault>& faults);

/// Runs the scenario's algorithms over the node processes; returns the exit code
/// (dds/exit_codes.h: 0 all ok, 3 a run failed, 128 + signal when `stop` was set, which ends the
/// run within a second with a report whose runs say `interrupted`). Throws dds::RunCollision
/// when another emulator of the same run is on the domain, std::exception when it cannot start.
int run_emulator(const EmulatorConfig& config, const std::atomic<bool>& stop);

}  // namespace aquapath::channel
