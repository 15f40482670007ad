/// Records the fuzzers' seed corpora from real traffic: runs the fixture's network in process for
/// each algorithm, with every agent behind a transport that writes down what it is delivered, in
/// the agent fuzzers' input format (fixture.h); and the first frames of each type for fuzz_wire.
///   make_seeds CORPUS_DIR   (writes CORPUS_DIR/fuzz_{sensor,robot,planner,wire}/...)

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/io/scenario.h"
#include "core/net/remote.h"
#include "core/run/network_runner.h"
#include "idl/wire.h"
#include "tests/fuzz/fixture.h"

namespace {
namespace core = aquapath::core;
namespace wire = aquapath::wire;
namespace fuzz = aquapath::fuzz;
namespace fs = std::filesystem;

void write(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

/// Hosts one agent and writes down each event it is delivered as the fuzzers encode it.
class Recorder : public core::StepTransport {
 public:
  Recorder(core::Agent& agent, std::vector<std::uint8_t> header) : host_(agent), input_(std::move(header)) {}
  core::StepReply step(const core::StepRequest& r) override {
    if (r.kind == core::StepKind::kFrame) {
      const std::vector<std::uint8_t> bytes = wire::serialize(r.frame);
      if (bytes.size() <= 255) {
        input_.push_back(static_cast<std::uint8_t>(r.frame.payload.index()));  // time nibble 0, no timer bit
        input_.push_back(static_cast<std::uint8_t>(bytes.size()));
        input_.insert(input_.end(), bytes.begin(), bytes.end());
        frames_.push_back({r.frame.payload.index(), bytes});
      }
    } else if (r.kind == core::StepKind::kTimer) {
      const auto it = std::find(timers_.begin(), timers_.end(), r.timer_id);
      if (it != timers_.end()) {
        const std::size_t index = static_cast<std::size_t>(it - timers_.begin());
        for (unsigned op = 0; op < 256; ++op) {  // an opcode with the timer bit that picks this timer
          if ((op & fuzz::kTimerBit) && op % timers_.size() == index) {
            input_.push_back(static_cast<std::uint8_t>(op));
            break;
          }
        }
      }
    }
    core::StepReply reply = host_.handle(r);
    for (const core::Action& a : reply.actions) {
      if (a.kind == core::Action::Kind::kSetTimer) timers_.push_back(a.timer_id);
    }
    return reply;
  }
  const std::vector<std::uint8_t>& input() const { return input_; }
  const std::vector<std::pair<std::size_t, std::vector<std::uint8_t>>>& frames() const { return frames_; }

 private:
  core::AgentHost host_;
  std::vector<std::uint8_t> input_;
  std::vector<std::uint32_t> timers_;
  std::vector<std::pair<std::size_t, std::vector<std::uint8_t>>> frames_;
};

std::uint8_t index_in(const std::vector<core::Algorithm>& list, core::Algorithm a) {
  return static_cast<std::uint8_t>(std::find(list.begin(), list.end(), a) - list.begin());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path dir(argv[1]);
  const core::Scenario scenario = core::parse_scenario(fuzz::kScenario, "fuzz");
  const core::SensingObjective objective(scenario.column, scenario.covariance);
  std::map<std::size_t, int> wire_seeds;  // per frame type
  for (core::Algorithm a :
       {core::Algorithm::kDepth, core::Algorithm::kAdaptive, core::Algorithm::kVoronoi, core::Algorithm::kTanBug}) {
    const core::NetworkPlan plan = core::make_run_plan(scenario, objective, a, {}, wire::cdr_size);
    core::NetworkNodes nodes = core::make_nodes(plan);
    std::map<core::NodeId, std::unique_ptr<Recorder>> recorders;
    const std::string name = core::to_string(a);
    for (std::size_t i = 0; i < nodes.sensors.size(); ++i) {
      const auto list = fuzz::algorithms_of(fuzz::kSensorRole);
      recorders[nodes.sensors[i]->id()] = std::make_unique<Recorder>(
          *nodes.sensors[i], std::vector<std::uint8_t>{index_in(list, a), static_cast<std::uint8_t>(i)});
    }
    if (nodes.robot) {
      recorders[core::kRobotId] = std::make_unique<Recorder>(
          *nodes.robot, std::vector<std::uint8_t>{index_in(fuzz::algorithms_of(fuzz::kRobotRole), a), 0});
    }
    if (nodes.planner) {
      recorders[core::kPlannerId] = std::make_unique<Recorder>(*nodes.planner, std::vector<std::uint8_t>{0, 0});
    }
    core::RemoteNodes remote;
    remote.transport = [&](core::NodeId id) -> core::StepTransport& { return *recorders.at(id); };
    remote.initial_motion = [&](core::NodeId id) {
      if (id == core::kRobotId) return nodes.robot->motion();
      if (id == core::kPlannerId) return nodes.planner->motion();
      for (auto& s : nodes.sensors) {
        if (s->id() == id) return s->motion();
      }
      return core::Motion{};
    };
    remote.reports = [&](std::vector<core::SensorReport>& s, std::optional<core::RobotReport>& r,
                         std::optional<core::PlannerReport>& p) {
      for (auto& agent : nodes.sensors) s.push_back(core::report_of(*agent, plan));
      if (nodes.robot) r = core::report_of(*nodes.robot);
      if (nodes.planner) p = core::report_of(*nodes.planner);
    };
    const core::RunRecord rec = core::run_network_one(scenario, a, {}, wire::cdr_size, &remote);
    std::printf("%s: %s, %zu agents recorded\n", name.c_str(), rec.status.c_str(), recorders.size());
    for (const auto& [id, r] : recorders) {
      const char* role = id == core::kRobotId ? "fuzz_robot" : id == core::kPlannerId ? "fuzz_planner" : "fuzz_sensor";
      write(dir / role / (name + "-" + std::to_string(id)), r->input());
      for (const auto& [type, bytes] : r->frames()) {
        if (wire_seeds[type]++ >= 3) continue;
        std::vector<std::uint8_t> seed{static_cast<std::uint8_t>(type)};
        seed.insert(seed.end(), bytes.begin(), bytes.end());
        write(dir / "fuzz_wire" /
                  (std::string(wire::type_name(type)).substr(10) + "-" + std::to_string(wire_seeds[type])),
              seed);
      }
    }
  }
  return 0;
}
