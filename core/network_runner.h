#pragma once
/// `--mode network`: the agents' protocols over the simulated acoustic channel, in one process.

#include "core/netsim.h"
#include "core/runner.h"

namespace aquapath::core {

/// Runs `algorithm` as protocols over the scenario's channel (the defaults of SCENARIO.md when it
/// has none). `payload_bytes` sizes a frame's IDL sample (idl/wire.h's cdr_size in the tools).
Report run_network(const Scenario& scenario, Algorithm algorithm, const FrameSizer& payload_bytes);

/// One algorithm from the scenario's layout (see AlgorithmRunner).
RunRecord run_network_one(const Scenario& scenario, Algorithm algorithm, const std::vector<double>& sense_at_x,
                          const FrameSizer& payload_bytes);

}  // namespace aquapath::core
