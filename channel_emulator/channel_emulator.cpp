#include "channel_emulator/channel_emulator.h"

#include <fcntl.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "aquapath.h"
#include "aquapathPubSubTypes.h"
#include "core/io/outputs.h"
#include "core/run/roles.h"
#include "dds/exit_codes.h"
#include "dds/lockstep.h"
#include "dds/node_host.h"
#include "dds/topics.h"
#include "idl/wire.h"

namespace aquapath::channel {

namespace {
using std::chrono::milliseconds;
milliseconds ms(double s) { return milliseconds(static_cast<long long>(s * 1000.0)); }

/// Asks run.sh to start sensor `id`'s process again: a line on its pipe (opened, written, closed).
void respawn(const std::string& fifo, core::NodeId id) {
  // Non-blocking: run.sh holds the pipe open for reading; if it does not, nobody will respawn it.
  const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd < 0) throw std::runtime_error("cannot ask for sensor " + std::to_string(id) + "'s restart on " + fifo);
  const std::string line = std::to_string(id) + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot ask for sensor " + std::to_string(id) + "'s restart on " + fifo);
}

/// The record of a sub-run that did not end by itself: `status` failed or interrupted, and why.
core::RunRecord unfinished(core::Algorithm a, const core::Scenario& sc, const std::string& status,
                           const std::string& message) {
  core::RunRecord rec;
  rec.algorithm = core::to_string(a);
  rec.mode = "network";
  rec.status = status;
  rec.message = message;
  rec.sensor_ids = sc.layout.sensor_ids;
  rec.sensors = rec.sensors_initial = sc.layout.sensors;
  return rec;
}
}  // namespace

namespace {
/// NODE@T of --kill / --restart: the node (a present sensor id, or robot where `robot_ok`) and T.
core::NodeFault node_at(const std::string& option, const std::string& k, const core::Scenario& scenario,
                        bool robot_ok) {
  const auto bad = [&](const std::string& why) { throw core::ScenarioError(option + " " + k + ": " + why); };
  const size_t at = k.find('@');
  if (at == std::string::npos) {
    bad(robot_ok ? "must be NODE@T (a sensor id or robot, @ a simulated time in s)"
                 : "must be SENSOR@T (a sensor id, @ a simulated time in s)");
  }
  const std::string node = k.substr(0, at), time = k.substr(at + 1);
  core::NodeFault f;
  if (robot_ok && node == "robot") {
    f.node = core::kRobotId;
  } else {
    const bool digits = !node.empty() && node.size() <= 5 && node.find_first_not_of("0123456789") == std::string::npos;
    const int id = digits ? std::stoi(node) : -1;
    const auto& ids = scenario.layout.sensor_ids;
    if (std::find(ids.begin(), ids.end(), id) == ids.end())
      bad("'" + node + "' is not a present sensor id" + (robot_ok ? " or robot" : ""));
    f.node = static_cast<core::NodeId>(id);
  }
  char* end = nullptr;
  const double t = std::strtod(time.c_str(), &end);
  if (time.empty() || end != time.c_str() + time.size() || !(t >= 0.0 && t <= 1e7)) {
    bad("'" + time + "' is not a simulated time in [0, 1e7] s");
  }
  f.from_s = f.to_s = t;
  return f;
}
}  // namespace

std::vector<core::NodeFault> kill_faults(const std::vector<std::string>& kills, const core::Scenario& scenario) {
  std::vector<core::NodeFault> out;
  for (const std::string& k : kills) {
    core::NodeFault f = node_at("--kill", k, scenario, true);
    f.kind = core::NodeFault::Kind::kCrash;
    out.push_back(f);
  }
  return out;
}

std::vector<core::NodeFault> restart_faults(const std::vector<std::string>& restarts, const core::Scenario& scenario,
                                            const std::vector<core::NodeFault>& faults) {
  std::vector<core::NodeFault> all = faults, out;
  for (const std::string& k : restarts) {
    core::NodeFault f = node_at("--restart", k, scenario, false);
    f.kind = core::NodeFault::Kind::kRestart;
    if (!core::restarts_after_a_crash(all, f)) {
      throw core::ScenarioError(
          "--restart " + k + ": sensor " + std::to_string(f.node) +
          " has no crash before it to restart from (a faults entry or --kill at an earlier time)");
    }
    all.push_back(f);
    out.push_back(f);
  }
  return out;
}

int run_emulator(const EmulatorConfig& config, const std::atomic<bool>& stop) {
  auto log = spdlog::stderr_color_mt("aquapath-channel");
  log->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  core::Scenario scenario = core::load_scenario(config.scenario_path);
  for (const core::NodeFault& f : kill_faults(config.kills, scenario)) scenario.faults.push_back(f);
  for (const core::NodeFault& f : restart_faults(config.restarts, scenario, scenario.faults))
    scenario.faults.push_back(f);
  const core::Algorithm alg =
      config.algorithm.empty() ? scenario.algorithm : core::parse_algorithm(config.algorithm, "--algorithm");

  dds::Participant participant(config.domain, "aquapath-channel");
  dds::EmulatorLink link(participant, config.run, ms(config.step_timeout_s), &stop);
  // Before any node is started (run.sh waits for this line): is this run already on the domain?
  std::string interrupted;  // why the run stopped early, if a signal stopped it
  try {
    log->info("claiming run '{}' on domain {} ({} s window)", config.run, config.domain, config.claim_window_s);
    link.claim(ms(config.claim_window_s));
    log->info("run '{}' claimed on domain {}: no other emulator of it", config.run, config.domain);

    // Every process this run needs must be up before the clock starts. The endpoints to them are
    // made now, while the held nodes' hellos come in (their endpoints exist already). Made before
    // the claim, scale-200's 1 400 writers delayed it by ~13 s at load 22.
    const std::vector<core::NodeId> processes = core::node_ids(scenario.layout.sensor_ids, alg);
    link.open(processes);

    log->info("waiting for {} nodes of run '{}' on domain {}", processes.size(), config.run, config.domain);
    link.wait_hellos(dds::kProcessUp, processes, ms(config.startup_timeout_s));
    log->info("all nodes up; matching their endpoints");
    // Every writer and reader of the run matched before the first step: no step waits for discovery.
    link.wait_matched(processes, ms(config.startup_timeout_s));
    log->info("all endpoints matched; the virtual clock starts");
  } catch (const dds::Interrupted& e) {
    interrupted = e.what();  // every sub-run below is reported interrupted
  }

  eprosima::fastdds::dds::DataWriter* stats =
      participant.writer<aquapath::LinkStatsPubSubType>(dds::topic::kLinkStats, dds::ctl(config.run));
  std::uint32_t sub_run = 0;
  // Sensors whose process crashed (killed) and did not restart: a later sub-run starts them again.
  std::set<core::NodeId> dead;
  const core::Report report = core::run_scenario(
      scenario, alg, [&](core::Algorithm a, const core::Scenario& sc, const std::vector<double>& xs) {
        if (stop || !interrupted.empty()) {
          return unfinished(a, sc, "interrupted", interrupted.empty() ? "not started: interrupted" : interrupted);
        }
        const std::uint32_t k = ++sub_run;
        aquapath::RunOrder order = dds::make_order(dds::OrderCommand::kPrepare, k);
        order.algorithm(static_cast<std::uint8_t>(a));
        order.per_gap(static_cast<std::uint16_t>(sc.waypoints_per_gap));
        for (const core::Point& p : sc.layout.sensors) order.sensor_depths_m().push_back(p.z_m);
        order.sense_at_x_m(xs);
        order.x_quantum_m(sc.channel.value_or(core::ChannelConfig{}).x_quantum_m);
        link.order(order);
        const std::vector<core::NodeId> ids = core::node_ids(sc.layout.sensor_ids, a);
        core::RunRecord rec;
        try {
          // Every sensor takes part in every sub-run (as in process): one killed in an earlier
          // sub-run has its process started again, which prepares this one.
          std::set<std::uint32_t> asked;  // old pids: a process of several sensors is asked for once
          for (core::NodeId id : ids) {
            if (!dead.count(id)) continue;
            const auto old = link.pids().find(id);
            const bool ask = old == link.pids().end() || asked.insert(old->second).second;
            log->info("sensor {} crashed in an earlier sub-run: {}", id,
                      config.respawn_fifo.empty() ? "waiting for a new process of it (aquapath-node --respawned)"
                                                  : "its process is started again");
            if (ask && !config.respawn_fifo.empty()) respawn(config.respawn_fifo, id);
            link.rejoin(id, order, ms(config.startup_timeout_s));
            dead.erase(id);
          }
          const auto motions = link.wait_hellos(k, ids, ms(config.startup_timeout_s));
          core::RemoteNodes remote;
          remote.transport = [&](core::NodeId id) -> core::StepTransport& { return link.transport(k, id); };
          remote.initial_motion = [&](core::NodeId id) { return motions.at(id); };
          const auto wall_start = std::chrono::steady_clock::now();
          if (config.real_time_scale > 0.0) {
            // Real time with a scale factor: an event at simulated t happens no earlier than t / scale
            // wall seconds after the sub-run began (for demonstrations and, later, hardware).
            remote.pace = [&, wall_start](core::SimTime t) {
              std::this_thread::sleep_until(wall_start +
                                            std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>(t / config.real_time_scale)));
            };
          }
          // A crash (a `faults` entry, --kill, or a node found gone): its process is killed, and
          // no report is asked of it.
          std::set<core::NodeId> gone;
          remote.crashed = [&](core::NodeId id, core::SimTime t) {
            gone.insert(id);
            if (core::role_of(id) == core::Role::kSensor) dead.insert(id);
            link.ended(id);
            const auto pid = link.pids().find(id);
            if (pid != link.pids().end() && pid->second > 0) ::kill(static_cast<pid_t>(pid->second), SIGKILL);
            log->warn("{} crashed at simulated time {} s: its process is killed, the run goes on",
                      std::string(core::to_string(core::role_of(id))) + " " + std::to_string(id), t);
          };
          // A restart (a `faults` entry or --restart): the sensor's process is started again
          // (run.sh, asked through --respawn's pipe; or by hand) and hosts the restarted agent.
          remote.restart = [&](core::NodeId id, double depth_m, core::SimTime t, std::uint32_t steps_before) {
            const auto pid = link.pids().find(id);
            for (const auto& [other, p] : link.pids()) {
              if (pid != link.pids().end() && other != id && p == pid->second) {
                throw std::runtime_error("sensor " + std::to_string(id) + " restarts at " + std::to_string(t) +
                                         " s, but its process also hosted node " + std::to_string(other) +
                                         ": a restart needs one sensor per process (run.sh --per-process 1)");
              }
            }
            log->warn("sensor {} restarts at simulated time {} s at depth {} m: {}", id, t, depth_m,
                      config.respawn_fifo.empty() ? "waiting for a new process of it (aquapath-node --respawned)"
                                                  : "its process is started again");
            if (!config.respawn_fifo.empty()) respawn(config.respawn_fifo, id);
            aquapath::RunOrder again = order;
            again.depth_m(depth_m);
            again.steps_before(steps_before);
            const core::Motion m = link.restart(id, again, ms(config.startup_timeout_s));
            gone.erase(id);
            dead.erase(id);
            log->info("sensor {} is back (pid {})", id, link.pids().at(id));
            return m;
          };
          remote.reports = [&](std::vector<core::SensorReport>& s, std::optional<core::RobotReport>& r,
                               std::optional<core::PlannerReport>& p) {
            std::vector<core::NodeId> live;
            for (core::NodeId id : ids) {
              if (!gone.count(id)) live.push_back(id);
            }
            link.collect(k, live, s, r, p, ms(config.report_timeout_s));
          };
          remote.lookahead = config.lookahead;
          core::RemoteNodes::ClockStats clock;
          remote.clock = &clock;
          const long long rejected_before = link.rejected();
          rec = core::run_network_one(sc, a, xs, wire::cdr_size, &remote);
          const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
          if (clock.windows > 0) {
            log->info("{}: {} steps in {} windows (mean occupancy {:.2f}), {:.0f} steps/s over {:.2f} s", rec.algorithm,
                      clock.steps, clock.windows, static_cast<double>(clock.steps) / static_cast<double>(clock.windows),
                      static_cast<double>(clock.steps) / std::max(wall_s, 1e-9), wall_s);
          }
          rec.frames_rejected += link.rejected() - rejected_before;  // malformed samples on modem/tx
        } catch (const dds::Interrupted& e) {
          // SIGINT/SIGTERM: this sub-run ends here (and the later ones do not start).
          rec = unfinished(a, sc, "interrupted", e.what());
          interrupted = e.what();
        } catch (const dds::RunCollision&) {
          throw;
        } catch (const std::exception& e) {
          // A node process died or went silent: the run ends here, and says who.
          rec = unfinished(a, sc, "failed", e.what());
        }
        // Link statistics per node, out of band on ctl (the ledger's by-node breakdown).
        if (rec.ledger_breakdown.contains("by_node")) {
          for (const auto& n : rec.ledger_breakdown["by_node"]) {
            aquapath::LinkStats s;
            s.node(n.value("node", 0));
            s.bytes_sent(n.value("bytes_sent", 0u));
            s.frames_sent(n.value("frames_sent", 0u));
            s.frames_delivered(n.value("frames_delivered", 0u));
            s.frames_lost(n.value("frames_lost", 0u));
            s.frames_collided(n.value("frames_collided", 0u));
            stats->write(&s);
          }
        }
        log->info("{}: {} after {} iterations, {} bytes on the medium, {:.1f} s simulated{}", rec.algorithm, rec.status,
                  rec.iterations, rec.ledger.bytes_sent, rec.sim_time_s,
                  rec.message.empty() ? "" : " — " + rec.message);
        return rec;
      });

  link.order(dds::make_order(dds::OrderCommand::kShutdown));

  nlohmann::json extra;
  extra["distributed"] = true;
  extra["run"] = config.run;
  extra["domain"] = config.domain;
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& [id, pid] : link.pids()) {
    procs.push_back({{"node", id}, {"role", core::to_string(core::role_of(id))}, {"pid", pid}});
  }
  extra["processes"] = procs;
  std::cout << core::write_outputs(report, scenario, alg, config.out_dir, extra);
  std::cout << "report: " << config.out_dir << "/report.json\n";
  if (!interrupted.empty() || stop) {
    log->warn("stopped by signal {}: {}", dds::stop_signal(), interrupted.empty() ? "at the end" : interrupted);
    return dds::stopped_exit_code();
  }
  for (const auto& r : report.runs) {
    if (r.status != "ok" && r.status != "degraded") return dds::exit_code::kRunFailed;
  }
  return dds::exit_code::kOk;
}

}  // namespace aquapath::channel
