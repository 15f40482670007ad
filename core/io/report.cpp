#include "core/io/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/io/ledger_json.h"

namespace aquapath::core {

namespace {
using nlohmann::json;

double finite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::domain_error(std::string("report: ") + what + " is not finite");
  return v;
}

json points(const std::vector<Point>& pts) {
  json a = json::array();
  for (const Point& p : pts) a.push_back({{"x_m", finite(p.x_m, "x_m")}, {"z_m", finite(p.z_m, "z_m")}});
  return a;
}

json run_json(const RunRecord& r) {
  json sensors = json::array();
  for (size_t i = 0; i < r.sensors.size(); ++i) {
    const int id = i < r.sensor_ids.size() ? r.sensor_ids[i] : static_cast<int>(i + 1);
    sensors.push_back({{"id", id}, {"x_m", finite(r.sensors[i].x_m, "x_m")}, {"z_m", finite(r.sensors[i].z_m, "z_m")}});
  }
  json history = json::array();
  for (const IterationRecord& h : r.history) {
    history.push_back({{"iteration", h.iteration},
                       {"objective", finite(h.objective, "objective")},
                       {"sensing_objective", finite(h.sensing, "sensing objective")},
                       {"path_cost_m", finite(h.path_cost_m, "path cost")},
                       {"largest_move_m", finite(h.largest_move_m, "largest move")},
                       {"posterior_error", finite(h.posterior, "posterior")}});
  }
  json j = {
      {"algorithm", r.algorithm},
      {"mode", r.mode},
      {"waypoints_per_gap", r.waypoints_per_gap},
      {"status", r.status},
      {"converged", r.converged},
      {"iterations", r.iterations},
      {"posterior_error",
       {{"initial", finite(r.posterior_initial, "posterior initial")},
        {"final", finite(r.posterior_final, "posterior final")},
        {"final_without_robot", finite(r.posterior_final_without_robot, "posterior without robot")}}},
      {"objective",
       {{"initial", finite(r.objective_initial, "objective initial")},
        {"final", finite(r.objective_final, "objective final")}}},
      {"path_length_m", finite(r.path_length_m, "path length")},
      {"sensing_path_length_m", finite(r.sensing_path_length_m, "sensing path length")},
      {"travel_time_s", finite(r.travel_time_s, "travel time")},
      {"sensors", sensors},
      {"sensors_initial", points(r.sensors_initial)},
      {"waypoints_initial", points(r.waypoints_initial)},
      {"robot_path", points(r.robot_path)},
      {"sensing_points", points(r.sensing_points)},
      {"ledger",
       {{"bytes_sent", r.ledger.bytes_sent},
        {"frames_sent", r.ledger.frames_sent},
        {"frames_delivered", r.ledger.frames_delivered},
        {"frames_lost", r.ledger.frames_lost},
        {"frames_collided", r.ledger.frames_collided}}},
      {"sim_time_s", finite(r.sim_time_s, "sim time")},
      {"history", history},
  };
  if (!r.message.empty()) j["message"] = r.message;
  if (!r.lost_sensors.empty()) {
    nlohmann::json lost = nlohmann::json::array();
    std::vector<bool> used(r.restarted_sensors.size(), false);
    for (size_t i = 0; i < r.lost_sensors.size(); ++i) {
      const auto& l = r.lost_sensors[i];
      const int iteration = i < r.lost_at_iteration.size() ? r.lost_at_iteration[i] : 0;
      nlohmann::json e = {{"id", l.first}};
      if (iteration == 0 || r.mode == "network") e["lost_at_s"] = finite(l.second, "lost at");
      if (iteration > 0) e["lost_at_iteration"] = iteration;
      // Its restart: the first not yet taken of that sensor, after the loss.
      for (size_t k = 0; k < r.restarted_sensors.size(); ++k) {
        if (used[k] || r.restarted_sensors[k].first != l.first || r.restarted_sensors[k].second < l.second) continue;
        used[k] = true;
        e["restarted_at_s"] = finite(r.restarted_sensors[k].second, "restarted at");
        break;
      }
      lost.push_back(e);
    }
    j["lost_sensors"] = lost;
  }
  if (!r.schedule.empty()) {
    j["schedule"] = r.schedule;
    j["rounds_to_quiet"] = r.rounds_to_quiet;
    j["sensor_rounds_to_quiet"] = r.sensor_rounds_to_quiet;
  }
  if (r.mode == "network") {
    // A run that ended before its ledger was read (failed, interrupted) has the breakdown of an
    // empty ledger: zeros, never null.
    j["ledger_breakdown"] = r.ledger_breakdown.is_null() ? ledger_breakdown(Ledger{}) : r.ledger_breakdown;
    j["sim_time_converged_s"] = finite(r.sim_time_converged_s, "converge time");
    j["sim_time_dive_s"] = finite(r.sim_time_dive_s, "dive time");
    j["sim_time_end_s"] = finite(r.sim_time_end_s, "end time");
    j["frames_rejected"] = r.frames_rejected;
  }
  return j;
}
}  // namespace

void require_no_null(const nlohmann::json& j, const std::string& where) {
  if (j.is_null()) throw std::domain_error("report: " + where + " is null");
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    throw std::domain_error("report: " + where + " is not a finite number");
  }
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) require_no_null(v, where + "." + k);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) require_no_null(j[i], where + "[" + std::to_string(i) + "]");
  }
}

std::string to_json(const Report& report) {
  json runs = json::array();
  for (const RunRecord& r : report.runs) runs.push_back(run_json(r));
  json root = {{"scenario", report.scenario}, {"runs", runs}};
  require_no_null(root, "report");
  return root.dump(2) + "\n";
}

std::string to_markdown(const Report& report) {
  std::ostringstream out;
  out << "| algorithm | V | status | iterations | posterior initial | posterior final | final w/o robot | path length "
         "(m) | sensing path (m) | bytes sent | sim time (s) |\n";
  out << "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  out << std::fixed;
  for (const RunRecord& r : report.runs) {
    out << "| " << r.algorithm << " | " << r.waypoints_per_gap << " | " << r.status
        << (r.converged ? "" : (r.iterations ? " (not converged)" : "")) << " | " << r.iterations << " | "
        << std::setprecision(4) << r.posterior_initial << " | " << r.posterior_final << " | "
        << r.posterior_final_without_robot << " | " << std::setprecision(2) << r.path_length_m << " | "
        << r.sensing_path_length_m << " | " << r.ledger.bytes_sent << " | " << std::setprecision(1) << r.sim_time_s
        << " |\n";
  }
  return out.str();
}

std::string comparison_markdown(const Report& report) {
  std::vector<int> vs;
  for (const RunRecord& r : report.runs) {
    if (r.algorithm == "depth") continue;  // sensors only: no robot, no row
    if (std::find(vs.begin(), vs.end(), r.waypoints_per_gap) == vs.end()) vs.push_back(r.waypoints_per_gap);
  }
  auto find = [&](int v, const std::string& alg) -> const RunRecord* {
    for (const RunRecord& r : report.runs) {
      if (r.waypoints_per_gap == v && r.algorithm == alg) return &r;
    }
    return nullptr;
  };
  const std::vector<std::string> algs{"voronoi", "tanbug", "adaptive"};
  std::ostringstream out;
  out << std::fixed;
  out << "Path length through the sensing points (m, thesis Table 5.13), posterior error (final, with the robot), "
         "bytes on the medium and simulated time (0 in reference mode)\n\n";
  out << "| V | Voronoi path (m) | Tangent Bug path (m) | Adaptive path (m) | Voronoi posterior | Tangent Bug "
         "posterior | "
         "Adaptive posterior | Adaptive w/o robot | bytes V / T / A | sim time (s) V / T / A |\n";
  out << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (int v : vs) {
    out << "| " << v;
    for (const auto& a : algs) {
      const RunRecord* r = find(v, a);
      out << " | " << std::setprecision(2) << (r ? r->sensing_path_length_m : 0.0);
    }
    for (const auto& a : algs) {
      const RunRecord* r = find(v, a);
      out << " | " << std::setprecision(4) << (r ? r->posterior_final : 0.0);
    }
    const RunRecord* ad = find(v, "adaptive");
    out << " | " << std::setprecision(4) << (ad ? ad->posterior_final_without_robot : 0.0) << " | ";
    for (size_t i = 0; i < algs.size(); ++i) {
      const RunRecord* r = find(v, algs[i]);
      out << (i ? " / " : "") << (r ? r->ledger.bytes_sent : 0);
    }
    out << " | ";
    for (size_t i = 0; i < algs.size(); ++i) {
      const RunRecord* r = find(v, algs[i]);
      out << (i ? " / " : "") << std::setprecision(0) << (r ? r->sim_time_s : 0.0);
    }
    out << " |\n";
  }
  return out.str();
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot move " + tmp + " to " + path);
  }
}

}  // namespace aquapath::core
