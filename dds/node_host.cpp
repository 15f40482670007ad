#include "dds/node_host.h"

#include <poll.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "core/io/scenario.h"
#include "core/protocols/parallel_sensor_agent.h"
#include "core/protocols/sensor_agent.h"
#include "core/run/network_runner.h"
#include "dds/exit_codes.h"
#include "dds/lockstep.h"
#include "idl/wire.h"

namespace aquapath::dds {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler stores an int");
void on_signal(int s) {
  g_signal = s;
  g_stop = true;
}
}  // namespace

const std::atomic<bool>& install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return g_stop;
}

int stop_signal() { return g_signal; }

int stopped_exit_code() { return exit_code::kSignalBase + (g_signal ? g_signal.load() : SIGTERM); }

std::vector<core::NodeId> parse_id_list(const std::string& text) {
  std::vector<core::NodeId> ids;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto dash = part.find('-');
    try {
      const long lo = std::stol(part.substr(0, dash));
      const long hi = dash == std::string::npos ? lo : std::stol(part.substr(dash + 1));
      if (lo < 1 || hi < lo || hi > 0x7FFF) throw std::invalid_argument(part);
      for (long i = lo; i <= hi; ++i) ids.push_back(static_cast<core::NodeId>(i));
    } catch (const std::exception&) {
      throw std::invalid_argument("'" + part + "' is not a sensor id or range (e.g. 3, 1-10, 1,4,7-9)");
    }
  }
  if (ids.empty()) throw std::invalid_argument("no sensor ids in '" + text + "'");
  return ids;
}

int node_process_main(int argc, char** argv, core::Role role, const std::string& description) {
  NodeProcessConfig config;
  config.role = role;
  CLI::App app{description};
  app.add_option("--scenario", config.scenario_path, "scenario YAML (the same file the channel emulator reads)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--run", config.run, "run name: the prefix of its topics that isolates this run");
  app.add_option("--domain", config.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--idle-timeout", config.idle_timeout_s,
                 "seconds to wait for the run's channel emulator to appear before giving up (while it is there, "
                 "silence is waited out however long)")
      ->check(CLI::PositiveNumber);
  app.add_option("--gone-timeout", config.gone_timeout_s,
                 "seconds to wait for the channel emulator to come back once DDS found it gone (its participant "
                 "left or its lease expired) before giving up")
      ->check(CLI::PositiveNumber);
  app.add_flag("--respawned", config.respawned,
               "started again for a restart fault: ignore the orders before the restart addressed to this process");
  app.add_flag(
      "--hold", config.hold,
      "write and act on nothing of the run until stdin has closed (deploy/run.sh: once the emulator claimed the run)");
  std::string sensors;
  if (role == core::Role::kSensor) {
    app.add_option("--sensors", sensors, "sensor ids this process hosts: 3, 1-10 or 1,4,7-9")->required();
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option exits 2 (exit_codes.h), not CLI11's own numbers.
    return app.exit(e) == 0 ? 0 : aquapath::dds::exit_code::kBadInput;
  }
  const std::string name = argc > 0 ? std::string(argv[0]) : "aquapath-node";
  try {
    if (role == core::Role::kSensor) config.sensor_ids = parse_id_list(sensors);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: --sensors: %s\n", name.c_str(), e.what());
    return exit_code::kBadInput;
  }
  try {
    return run_node_process(config, install_stop_handlers());
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%s: stopped by signal %d (%s)\n", name.c_str(), stop_signal(), e.what());
    return stopped_exit_code();
  } catch (const core::ScenarioError& e) {
    std::fprintf(stderr, "%s: bad scenario: %s\n", name.c_str(), e.what());
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return exit_code::kError;
  }
}

int run_node_process(const NodeProcessConfig& config, const std::atomic<bool>& stop) {
  std::vector<core::NodeId> hosted = config.sensor_ids;
  std::string name = "aquapath-node";
  if (config.role == core::Role::kRobot) hosted = {core::kRobotId}, name = "aquapath-robot";
  if (config.role == core::Role::kPlanner) hosted = {core::kPlannerId}, name = "aquapath-planner";
  auto log = spdlog::stderr_color_mt(name + "-" + std::to_string(hosted.front()));
  log->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");

  const core::Scenario scenario = core::load_scenario(config.scenario_path);
  Participant participant(config.domain, name);
  // The run's endpoints exist from now on, held or not (discovery matches them while the emulator
  // claims the run); a held process writes nothing and acts on nothing it reads until released.
  NodeLink link(participant, config.run, hosted, &stop);
  if (config.hold) {
    // Until stdin closes (end of file or hang-up), polled so that a signal still stops the process.
    for (;;) {
      if (stop) {
        log->info("stopped by signal {} before joining the run", stop_signal());
        return stopped_exit_code();
      }
      pollfd in{STDIN_FILENO, POLLIN, 0};
      if (::poll(&in, 1, 100) <= 0) continue;  // timeout or a signal: look at `stop` again
      char buf[64];
      if ((in.revents & (POLLHUP | POLLERR | POLLNVAL)) || ::read(STDIN_FILENO, buf, sizeof buf) <= 0) break;
    }
  }
  for (core::NodeId id : hosted) link.hello(id, kProcessUp, core::Motion{});
  log->info("up: hosting {} node(s) of run '{}' on domain {}", hosted.size(), config.run, config.domain);

  // What one sub-run needs; rebuilt for each prepare order, exactly as the emulator builds it.
  struct SubRun {
    std::unique_ptr<core::Scenario> scenario;
    std::unique_ptr<core::SensingObjective> objective;
    std::unique_ptr<core::NetworkPlan> plan;
    core::NetworkNodes nodes;
    std::map<core::NodeId, std::unique_ptr<core::AgentHost>> hosts;
  };
  std::unique_ptr<SubRun> sub;
  std::uint32_t current = 0;
  std::map<core::NodeId, std::uint32_t> next_step;
  bool waiting_restart = config.respawned;  // ignore the past until an order addressed to us
  // Liveness of the emulator: DDS matching of its RunOrder writer, not the time since its last step.
  using Clock = std::chrono::steady_clock;
  const auto joined = Clock::now();
  bool seen_emulator = false;
  bool lost = false;          // the emulator was found gone (unmatched) ...
  Clock::time_point lost_at;  // ... then

  while (!stop) {
    const NodeLink::Next next = link.wait(current, next_step, std::chrono::milliseconds(500));
    for (const std::string& late : link.late_frames(std::chrono::seconds(5))) log->warn("{}", late);
    if (!next.order && !next.step) {
      const auto now = Clock::now();
      if (link.emulators() > 0) {
        if (lost)
          log->info("the channel emulator is back after {:.1f} s",
                    std::chrono::duration<double>(now - lost_at).count());
        seen_emulator = true;
        lost = false;
      } else if (seen_emulator) {
        if (!lost) {
          lost = true;
          lost_at = now;
          log->warn(
              "the channel emulator is gone (its RunOrder writer unmatched: it ended, or its lease expired); "
              "waiting {} s for it to come back",
              config.gone_timeout_s);
        } else if (now - lost_at > std::chrono::duration<double>(config.gone_timeout_s)) {
          log->error(
              "the channel emulator of run '{}' is gone (its RunOrder writer unmatched for {} s: it ended or "
              "its lease expired): giving up",
              config.run, config.gone_timeout_s);
          return exit_code::kEmulatorSilent;
        }
      } else if (now - joined > std::chrono::duration<double>(config.idle_timeout_s)) {
        log->error("no channel emulator of run '{}' appeared on domain {} in {} s: giving up", config.run,
                   config.domain, config.idle_timeout_s);
        return exit_code::kEmulatorSilent;
      }
      continue;
    }
    seen_emulator = true;  // an order or a step: only the emulator sends them
    lost = false;
    if (next.order) {
      const aquapath::RunOrder& o = *next.order;
      const std::optional<OrderCommand> command = command_of(o);
      if (!command) {
        log->warn("order with unknown command {} for sub-run {}: ignored", o.command(), o.run());
        continue;
      }
      if (*command == OrderCommand::kShutdown) {
        log->info("shutdown ordered");
        link.hello(hosted.front(), kProcessDown, core::Motion{});  // goodbye: the emulator need not wait
        return exit_code::kOk;
      }
      if (*command == OrderCommand::kReport) {
        if (!sub || o.run() != current || waiting_restart) continue;
        for (auto& [id, host] : sub->hosts) {
          if (id == core::kRobotId) {
            link.report(current, core::report_of(*sub->nodes.robot));
          } else if (id == core::kPlannerId) {
            link.report(current, core::report_of(*sub->nodes.planner));
          } else {
            core::SensorReport r = core::report_of(host->agent(), *sub->plan);
            r.rejected += link.rejected(id);  // malformed samples on its modem/rx channel too
            link.report(current, r);
          }
        }
        continue;
      }
      // OrderCommand::kPrepare; kRestart: a sensor of ours starts again in the sub-run; kJoin:
      // this process, started again, takes part in the sub-run from its start.
      const bool restart = *command == OrderCommand::kRestart;
      const bool addressed = restart || *command == OrderCommand::kJoin;
      const bool ours = addressed && o.pid() == static_cast<std::uint32_t>(::getpid()) &&
                        std::find(hosted.begin(), hosted.end(), o.node()) != hosted.end();
      if (addressed ? !ours : waiting_restart) continue;  // another process's; or the past
      waiting_restart = false;
      auto s = std::make_unique<SubRun>();
      core::Scenario sc =
          o.per_gap() == scenario.waypoints_per_gap ? scenario : core::with_waypoints_per_gap(scenario, o.per_gap());
      if (o.sensor_depths_m().size() != sc.layout.sensors.size()) {
        log->error("order for sub-run {} has {} sensor depths for {} sensors: ignored", o.run(),
                   o.sensor_depths_m().size(), sc.layout.sensors.size());
        continue;
      }
      const double x_quantum_m = core::protocol_config(sc).channel.x_quantum_m;
      if (o.x_quantum_m() != x_quantum_m) {
        log->error("order for sub-run {} has x quantum {} m, this process's scenario channel.x_quantum_m {} m: ignored",
                   o.run(), o.x_quantum_m(), x_quantum_m);
        continue;
      }
      for (size_t i = 0; i < sc.layout.sensors.size(); ++i) sc.layout.sensors[i].z_m = o.sensor_depths_m()[i];
      s->scenario = std::make_unique<core::Scenario>(sc);
      s->objective = std::make_unique<core::SensingObjective>(s->scenario->column, s->scenario->covariance);
      const auto algorithm = static_cast<core::Algorithm>(o.algorithm());
      s->plan = std::make_unique<core::NetworkPlan>(
          core::make_run_plan(*s->scenario, *s->objective, algorithm, o.sense_at_x_m(), wire::cdr_size));
      s->nodes = core::make_nodes(*s->plan);
      if (restart) {
        // The restarted agent in the plan's agent's place, as in process (core::make_restarted_sensor).
        const auto index = s->plan->sensor_index(o.node());
        if (!index) {
          log->error("restart order for sub-run {} names sensor {}, not in the plan: ignored", o.run(), o.node());
          continue;
        }
        s->nodes.sensors.at(*index) = core::make_restarted_sensor(*s->plan, *index, o.depth_m());
      }
      next_step.clear();
      for (auto& a : s->nodes.sensors) {
        if (restart ? a->id() == o.node() : std::find(hosted.begin(), hosted.end(), a->id()) != hosted.end())
          s->hosts[a->id()] = std::make_unique<core::AgentHost>(*a);
      }
      if (s->nodes.robot && config.role == core::Role::kRobot) {
        s->hosts[core::kRobotId] = std::make_unique<core::AgentHost>(*s->nodes.robot);
      }
      if (s->nodes.planner && config.role == core::Role::kPlanner) {
        s->hosts[core::kPlannerId] = std::make_unique<core::AgentHost>(*s->nodes.planner);
      }
      sub = std::move(s);
      current = o.run();
      for (auto& [id, host] : sub->hosts) {
        next_step[id] = restart ? o.steps_before() + 1 : 1;
        link.hello(id, current, host->agent().motion());
      }
      if (restart) {
        log->info("sub-run {}: sensor {} restarted at depth {} m (its steps go on from {})", current, o.node(),
                  o.depth_m(), o.steps_before() + 1);
      }
      log->debug("sub-run {}: {} of my nodes take part", current, sub->hosts.size());
      continue;
    }
    const core::StepRequest& req = *next.step;
    auto it = sub ? sub->hosts.find(req.node) : decltype(sub->hosts.end()){};
    if (!sub || it == sub->hosts.end()) continue;
    link.reply(current, it->second->handle(req));
    next_step[req.node] = req.step + 1;
  }
  log->info("stopped by signal {}", stop_signal());
  return stopped_exit_code();
}

}  // namespace aquapath::dds
