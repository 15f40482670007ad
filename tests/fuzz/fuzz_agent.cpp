// libFuzzer targets: each agent's frame handler (built three times: AQUAPATH_FUZZ_ROLE 0 sensor,
// 1 robot, 2 planner). A fixed 5-sensor scenario; the input picks the algorithm and the sensor,
// then a sequence of events: frames (a type byte, a length byte and that many payload bytes,
// decoded by the wire as a node process does) and timer firings. Whatever arrives, the agent
// reacts without throwing or crashing, its actions are well formed, and its report can be made.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

#include "core/io/scenario.h"
#include "core/net/remote.h"
#include "core/run/network_runner.h"
#include "idl/wire.h"
#include "tests/fuzz/fixture.h"

#ifndef AQUAPATH_FUZZ_ROLE
#define AQUAPATH_FUZZ_ROLE 0
#endif

namespace {
namespace core = aquapath::core;
namespace wire = aquapath::wire;
namespace fuzz = aquapath::fuzz;

struct Fixture {
  core::Scenario scenario = core::parse_scenario(fuzz::kScenario, "fuzz");
  core::SensingObjective objective{scenario.column, scenario.covariance};
  std::map<core::Algorithm, std::unique_ptr<core::NetworkPlan>> plans;
  Fixture() {
    for (core::Algorithm a :
         {core::Algorithm::kDepth, core::Algorithm::kAdaptive, core::Algorithm::kVoronoi, core::Algorithm::kTanBug}) {
      plans[a] = std::make_unique<core::NetworkPlan>(core::make_run_plan(scenario, objective, a, {}, wire::cdr_size));
    }
  }
};

void check(const core::StepReply& reply) {
  for (const core::Action& a : reply.actions) {
    if (a.kind == core::Action::Kind::kSend || a.kind == core::Action::Kind::kSurface) {
      if (wire::validate(a.frame)) std::abort();  // an agent never sends a malformed frame
    }
    if (a.kind == core::Action::Kind::kSetTimer && !(a.delay_s >= 0.0)) std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Fixture fixture;
  if (size < 2) return 0;
  constexpr int role = AQUAPATH_FUZZ_ROLE;
  static const std::vector<core::Algorithm> algorithms = fuzz::algorithms_of(role);
  const core::Algorithm algorithm = algorithms[data[0] % algorithms.size()];
  const core::NetworkPlan& plan = *fixture.plans.at(algorithm);
  core::NetworkNodes nodes = core::make_nodes(plan);
  core::Agent* agent = nullptr;
  if (role == 0) agent = nodes.sensors.at(data[1] % nodes.sensors.size()).get();
  if (role == 1) agent = nodes.robot.get();
  if (role == 2) agent = nodes.planner.get();
  if (!agent) std::abort();  // the plan must have the role the protocol needs
  core::AgentHost host(*agent);

  std::uint32_t step = 0;
  double t = 0.0;
  std::vector<std::uint32_t> timers;
  auto handle = [&](core::StepRequest req) {
    req.node = agent->id();
    req.step = ++step;
    req.time_s = t;
    const core::StepReply reply = host.handle(req);
    check(reply);
    for (const core::Action& a : reply.actions) {
      if (a.kind == core::Action::Kind::kSetTimer) timers.push_back(a.timer_id);
    }
  };
  handle(core::StepRequest{});  // kStart
  std::size_t at = 2;
  for (int events = 0; at < size && events < 64; ++events) {
    const std::uint8_t op = data[at++];
    t += 0.5 + (op >> 4);  // events in time order, as the simulator delivers them
    if (op & fuzz::kTimerBit) {
      if (timers.empty()) continue;
      core::StepRequest req;
      req.kind = core::StepKind::kTimer;
      req.timer_id = timers[op % timers.size()];
      handle(req);
      continue;
    }
    if (at >= size) break;
    const std::size_t wanted = data[at++];
    const std::size_t len = std::min(wanted, size - at);
    const wire::Decoded d = wire::deserialize(op % wire::kTypeCount, data + at, len);
    at += len;
    if (!d) continue;  // the node's MediumReader drops it before the agent sees it
    core::StepRequest req;
    req.kind = core::StepKind::kFrame;
    req.frame = *d.frame;
    handle(req);
  }
  if (role == 0) (void)core::report_of(static_cast<const core::SensorAgent&>(*agent), plan);
  if (role == 1) (void)core::report_of(*nodes.robot);
  if (role == 2) (void)core::report_of(*nodes.planner);
  return 0;
}
