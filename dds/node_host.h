#pragma once
/// The loop every node process runs: build the agents it hosts for each sub-run the emulator
/// orders, answer the emulator's steps with them, report, shut down on order or signal.

#include <atomic>
#include <string>
#include <vector>

#include "core/net/messages.h"
#include "core/run/roles.h"

namespace aquapath::dds {

/// One node process's configuration (parsed and checked once in main).
struct NodeProcessConfig {
  std::string scenario_path;
  std::string run = "aquapath";
  int domain = 0;
  core::Role role = core::Role::kSensor;
  std::vector<core::NodeId> sensor_ids;  ///< kSensor: the sensors this process hosts
  /// Give up when no channel emulator of the run has appeared (its RunOrder writer matched) this
  /// long after joining the run. Silence is not death: while the emulator is matched, the node
  /// waits for its turn however long (a node far down a token chain may wait many minutes).
  double idle_timeout_s = 600.0;
  /// Give up this long after the emulator was lost (its RunOrder writer unmatched: it ended, or
  /// its participant's lease expired) unless it came back.
  double gone_timeout_s = 60.0;
  /// Join the run's topics only once stdin has closed (deploy/run.sh starts the nodes while the
  /// emulator claims the run, and closes their stdin once it has): the process loads, reads the
  /// scenario and creates its participant meanwhile.
  bool hold = false;
  /// Started again (a `restart` fault, or a sub-run after the one it crashed in; docs/faults.md):
  /// the run is under way, so every order before the ORDER_RESTART or ORDER_JOIN addressed to this
  /// process (its pid) is the past and ignored.
  bool respawned = false;
};

/// Runs until shutdown; returns the process exit code (dds/exit_codes.h). `stop` is set by the
/// signal handler; a stop ends the process within a second.
int run_node_process(const NodeProcessConfig& config, const std::atomic<bool>& stop);

/// Parses "3", "1-10" or "1,4,7-9" into sensor ids; throws std::invalid_argument.
std::vector<core::NodeId> parse_id_list(const std::string& text);

/// The whole main of a node process: parses and checks the command line (`--help` lists it),
/// installs the signal handlers, runs, and returns the exit code.
int node_process_main(int argc, char** argv, core::Role role, const std::string& description);

/// Installs SIGINT/SIGTERM handlers that only set the flag (and note the signal).
const std::atomic<bool>& install_stop_handlers();

/// The signal that set the stop flag (0: none yet).
int stop_signal();

/// The exit code of a process stopped by a signal: 128 + the signal (130 SIGINT, 143 SIGTERM).
int stopped_exit_code();

}  // namespace aquapath::dds
