#include "core/study/sweep.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "core/run/network_runner.h"
#include "core/run/runner.h"
#include "core/study/plots.h"

namespace aquapath::core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string& text, char by) {
  std::vector<std::string> out;
  std::string part;
  std::stringstream in(text);
  while (std::getline(in, part, by)) out.push_back(part);
  if (!text.empty() && text.back() == by) out.push_back("");
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

/// A number written in full (`0.5`, `-3`, `1e-5`), or nullopt.
std::optional<double> strict_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string choices_text(const ScenarioKey& k) {
  std::string out;
  for (const std::string& c : k.choices) out += (out.empty() ? "" : " | ") + c;
  return out;
}

/// Checks one value of `k` given as text; throws naming the option and key.
void check_value(const ScenarioKey& k, const std::string& value, const std::string& where) {
  auto fail = [&](const std::string& what) { throw ScenarioError(where + ": '" + value + "' " + what); };
  switch (k.type) {
    case KeyType::kChoice:
      if (std::find(k.choices.begin(), k.choices.end(), value) == k.choices.end()) {
        fail("is not one of: " + choices_text(k) + " (or * for all)");
      }
      return;
    case KeyType::kBool:
      if (value != "true" && value != "false") fail("is not true or false");
      return;
    case KeyType::kNumber:
    case KeyType::kInteger:
    case KeyType::kNumberOrList: {
      const std::optional<double> v = strict_number(value);
      if (!v) fail("is not a number");
      if (k.type == KeyType::kInteger && *v != std::floor(*v)) fail("is not a whole number");
      if (!k.range.contains(*v)) fail("is out of range: must be " + k.range.requirement());
      return;
    }
    default:
      throw ScenarioError(where + ": a list key cannot be varied");
  }
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Layout `index`'s depths: its own generator, so any thread draws the same layout.
void randomize(Scenario& sc, RandomDepths random, std::uint64_t seed, size_t index) {
  if (random == RandomDepths::kNone) return;
  std::mt19937_64 rng(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(index))));
  auto draw = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * sc.column.depth_m; };
  for (Point& p : sc.layout.sensors) p.z_m = draw();
  if (random == RandomDepths::kNodes) {
    for (Point& p : sc.layout.waypoints) p.z_m = draw();
  }
}

std::string run_label(Algorithm algorithm, const RunRecord& r) {
  if (algorithm == Algorithm::kAll && r.algorithm != "depth") {
    return r.algorithm + " V=" + std::to_string(r.waypoints_per_gap);
  }
  return r.algorithm;
}

/// What a task keeps of its report: the metrics of every run.
struct TaskOut {
  std::vector<std::string> labels;
  std::vector<std::string> algorithms;
  std::vector<int> per_gap;
  std::vector<std::vector<double>> metrics;  // [run][metric]
  std::vector<bool> ok;
};

TaskOut digest(const Report& report, Algorithm algorithm) {
  TaskOut out;
  for (const RunRecord& r : report.runs) {
    out.labels.push_back(run_label(algorithm, r));
    out.algorithms.push_back(r.algorithm);
    out.per_gap.push_back(r.waypoints_per_gap);
    out.ok.push_back(r.status == "ok");
    std::vector<double> m;
    for (const RunMetric& metric : run_metrics()) m.push_back(r.status == "ok" ? metric.of(r) : kNaN);
    out.metrics.push_back(std::move(m));
  }
  return out;
}

/// Win counts and paired differences within each group of runs with the same V (not depth).
void compare_groups(SweepPoint& point, int layouts) {
  std::map<int, std::vector<size_t>> groups;
  for (size_t r = 0; r < point.runs.size(); ++r) {
    if (point.runs[r].algorithm != "depth") groups[point.runs[r].waypoints_per_gap].push_back(r);
  }
  const size_t posterior = metric_index("posterior_final"), path = metric_index("sensing_path_length_m");
  for (const auto& [v, members] : groups) {
    if (members.size() < 2) continue;
    for (int l = 0; l < layouts; ++l) {
      for (size_t m : {posterior, path}) {
        double best = INFINITY;
        int count = 0;
        size_t winner = 0;
        for (size_t r : members) {
          const double x = point.runs[r].values[m][static_cast<size_t>(l)];
          if (!std::isfinite(x)) continue;
          if (x < best)
            best = x, count = 1, winner = r;
          else if (x == best)
            ++count;
        }
        if (count == 1) {
          (m == posterior ? point.runs[winner].wins_posterior : point.runs[winner].wins_path) += 1;
        } else if (m == posterior) {
          ++point.ties_posterior;
        }
      }
    }
    for (size_t i = 0; i < members.size(); ++i) {
      for (size_t j = i + 1; j < members.size(); ++j) {
        for (size_t m : {posterior, path}) {
          const SweepRun& a = point.runs[members[i]];
          const SweepRun& b = point.runs[members[j]];
          PairedDifference d{a.label, b.label, run_metrics()[m].name, {}, 0};
          std::vector<double> diff;
          for (int l = 0; l < layouts; ++l) {
            const double x = a.values[m][static_cast<size_t>(l)] - b.values[m][static_cast<size_t>(l)];
            diff.push_back(x);
            if (x < 0.0) ++d.a_better;
          }
          d.difference = summarize(diff);
          point.paired.push_back(d);
        }
      }
    }
  }
}

}  // namespace

std::string to_string(RandomDepths r) {
  switch (r) {
    case RandomDepths::kNone:
      return "none";
    case RandomDepths::kSensors:
      return "sensors";
    case RandomDepths::kNodes:
      return "nodes";
  }
  return "?";
}

RandomDepths parse_random_depths(const std::string& name, const std::string& option) {
  for (RandomDepths r : {RandomDepths::kNone, RandomDepths::kSensors, RandomDepths::kNodes}) {
    if (to_string(r) == name) return r;
  }
  throw ScenarioError(option + ": '" + name + "' is not one of: none | sensors | nodes");
}

VaryAxis parse_vary(const std::string& expression, const std::string& option) {
  const size_t eq = expression.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError(option + " '" + expression +
                        "': expected KEY=FROM:TO:STEP or KEY=V1,V2,… (KEY a scenario key)");
  }
  VaryAxis axis{trim(expression.substr(0, eq)), {}};
  const std::string text = trim(expression.substr(eq + 1));
  const std::string where = option + " " + axis.key;
  const ScenarioKey* key = find_scenario_key(axis.key);
  if (!key || axis.key.find("[]") != std::string::npos) {
    throw ScenarioError(where + ": not a scenario key (aquapath-sim scenario-keys lists them)");
  }
  if (key->type != KeyType::kNumber && key->type != KeyType::kInteger && key->type != KeyType::kChoice &&
      key->type != KeyType::kBool && key->type != KeyType::kNumberOrList) {
    throw ScenarioError(where + ": a list key cannot be varied (vary a scalar key)");
  }
  if (text.empty()) throw ScenarioError(where + ": no values after '='");
  if (key->type == KeyType::kChoice && text == "*") {
    axis.values = key->choices;
    return axis;
  }
  const bool numeric = key->type != KeyType::kChoice && key->type != KeyType::kBool;
  if (numeric && text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = split(text, ':');
    if (parts.size() != 3) throw ScenarioError(where + ": range '" + text + "' must be FROM:TO:STEP");
    const auto from = strict_number(trim(parts[0])), to = strict_number(trim(parts[1])),
               step = strict_number(trim(parts[2]));
    if (!from || !to || !step) throw ScenarioError(where + ": range '" + text + "' must be three numbers FROM:TO:STEP");
    if (!(*step > 0.0)) throw ScenarioError(where + ": range '" + text + "': STEP must be > 0");
    if (!(*to >= *from)) throw ScenarioError(where + ": range '" + text + "': TO must be >= FROM");
    const double count = std::floor((*to - *from) / *step + 1e-9) + 1.0;
    if (count > 100000) throw ScenarioError(where + ": range '" + text + "' has more than 100000 values");
    for (int i = 0; i < static_cast<int>(count); ++i) {
      axis.values.push_back(shortest(*from + i * *step));
    }
  } else {
    for (const std::string& v : split(text, ',')) axis.values.push_back(trim(v));
  }
  for (const std::string& v : axis.values) {
    if (v.empty()) throw ScenarioError(where + ": an empty value in '" + text + "'");
    check_value(*key, v, where);
  }
  return axis;
}

const std::vector<RunMetric>& run_metrics() {
  static const std::vector<RunMetric> metrics = {
      {"posterior_initial", "initial posterior error", [](const RunRecord& r) { return r.posterior_initial; }},
      {"posterior_final", "posterior error", [](const RunRecord& r) { return r.posterior_final; }},
      {"posterior_final_without_robot", "posterior error without the robot",
       [](const RunRecord& r) { return r.posterior_final_without_robot; }},
      {"path_length_m", "path length (m)", [](const RunRecord& r) { return r.path_length_m; }},
      {"sensing_path_length_m", "path through the sensing points (m)",
       [](const RunRecord& r) { return r.sensing_path_length_m; }},
      {"iterations", "iterations", [](const RunRecord& r) { return static_cast<double>(r.iterations); }},
      {"converged", "converged (fraction)", [](const RunRecord& r) { return r.converged ? 1.0 : 0.0; }},
      {"objective_initial", "initial objective", [](const RunRecord& r) { return r.objective_initial; }},
      {"objective_final", "final objective", [](const RunRecord& r) { return r.objective_final; }},
      {"travel_time_s", "travel time (s)", [](const RunRecord& r) { return r.travel_time_s; }},
      {"bytes_sent", "bytes sent", [](const RunRecord& r) { return static_cast<double>(r.ledger.bytes_sent); }},
      {"frames_sent", "frames sent", [](const RunRecord& r) { return static_cast<double>(r.ledger.frames_sent); }},
      {"sim_time_s", "simulated time (s)", [](const RunRecord& r) { return r.sim_time_s; }},
      {"sim_time_converged_s", "simulated time to converge (s)",
       [](const RunRecord& r) { return r.sim_time_converged_s; }},
      {"frames_collided", "frames collided",
       [](const RunRecord& r) { return static_cast<double>(r.ledger.frames_collided); }},
  };
  return metrics;
}

size_t metric_index(const std::string& metric) {
  for (size_t i = 0; i < run_metrics().size(); ++i) {
    if (run_metrics()[i].name == metric) return i;
  }
  throw std::out_of_range("no run metric " + metric);
}

const RunMetric& find_run_metric(const std::string& name, const std::string& key) {
  for (const RunMetric& m : run_metrics()) {
    if (m.name == name) return m;
  }
  std::string names;
  for (const RunMetric& m : run_metrics()) names += (names.empty() ? "" : " | ") + m.name;
  throw ScenarioError(key + ": '" + name + "' is not a metric: " + names);
}

const std::vector<std::string>& network_metrics() {
  static const std::vector<std::string> names = {"bytes_sent", "frames_collided", "sim_time_s", "sim_time_converged_s"};
  return names;
}

bool numeric_axis(const VaryAxis& axis) {
  if (axis.values.empty()) return false;
  for (const std::string& v : axis.values) {
    if (!strict_number(v)) return false;
  }
  return true;
}

std::string assignment_text(const std::vector<KeyOverride>& assignment) {
  std::string out;
  for (const KeyOverride& o : assignment) out += (out.empty() ? "" : ", ") + o.path + "=" + o.value;
  return out.empty() ? "(the scenario as given)" : out;
}

void parallel_for(size_t count, int jobs, const std::function<void(size_t)>& task, const SweepProgress& progress) {
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  size_t done = 0;
  std::exception_ptr error;
  auto work = [&] {
    for (size_t t = next++; t < count && !stop; t = next++) {
      try {
        task(t);
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) progress(done, count);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  const size_t threads = std::min<size_t>(static_cast<size_t>(std::max(jobs, 1)), count);
  for (size_t i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

SweepResult run_sweep(const SweepSpec& spec, const SweepProgress& progress) {
  if (spec.layouts < 1) throw ScenarioError("--layouts: " + std::to_string(spec.layouts) + " must be at least 1");
  if (spec.jobs < 1) throw ScenarioError("--jobs: " + std::to_string(spec.jobs) + " must be at least 1");
  if (spec.network && !spec.payload_bytes) throw std::invalid_argument("run_sweep: network mode needs payload_bytes");
  const std::string text = spec.scenario_text.empty() ? read_text_file(spec.scenario_path) : spec.scenario_text;
  std::vector<std::vector<KeyOverride>> grid{{}};
  for (const VaryAxis& axis : spec.vary) {
    std::vector<std::vector<KeyOverride>> next;
    for (const auto& g : grid) {
      for (const std::string& v : axis.values) {
        next.push_back(g);
        next.back().push_back({axis.key, v});
      }
    }
    grid = std::move(next);
  }
  SweepResult result;
  result.spec = spec;
  std::vector<Algorithm> algorithms;
  for (const auto& assignment : grid) {
    std::vector<KeyOverride> overrides = spec.fixed;
    overrides.insert(overrides.end(), assignment.begin(), assignment.end());
    SweepPoint point;
    point.assignment = assignment;
    try {
      point.scenario = parse_scenario(text, spec.scenario_path, overrides);
    } catch (const ScenarioError& e) {
      if (assignment.empty()) throw;
      throw ScenarioError("--vary " + assignment_text(assignment) + ": " + e.what());
    }
    algorithms.push_back(spec.algorithm.value_or(point.scenario.algorithm));
    result.points.push_back(std::move(point));
  }

  const size_t layouts = static_cast<size_t>(spec.layouts);
  const size_t total = result.points.size() * layouts;
  std::vector<TaskOut> outs(total);
  std::vector<Report> examples(result.points.size());
  std::mutex mutex;
  parallel_for(
      total, spec.jobs,
      [&](size_t t) {
        const size_t p = t / layouts, l = t % layouts;
        Scenario sc = result.points[p].scenario;
        randomize(sc, spec.random, spec.seed, l);
        Report report;
        if (spec.network) {
          report = run_scenario(sc, algorithms[p], [&](Algorithm a, const Scenario& s, const std::vector<double>& xs) {
            return run_network_one(s, a, xs, spec.payload_bytes);
          });
        } else {
          report = run_reference(sc, algorithms[p], {}, RunOptions{l == 0});
        }
        outs[t] = digest(report, algorithms[p]);
        if (l == 0) {
          std::lock_guard<std::mutex> lock(mutex);
          examples[p] = std::move(report);
          result.points[p].scenario = sc;
        }
      },
      progress);

  for (size_t p = 0; p < result.points.size(); ++p) {
    SweepPoint& point = result.points[p];
    point.example = std::move(examples[p]);
    const TaskOut& first = outs[p * layouts];
    for (size_t r = 0; r < first.labels.size(); ++r) {
      SweepRun run;
      run.label = first.labels[r];
      run.algorithm = first.algorithms[r];
      run.waypoints_per_gap = first.per_gap[r];
      run.values.assign(run_metrics().size(), std::vector<double>(layouts, kNaN));
      for (size_t l = 0; l < layouts; ++l) {
        const TaskOut& o = outs[p * layouts + l];
        if (o.labels.size() != first.labels.size() || o.labels[r] != run.label) {
          throw std::logic_error("sweep: layout " + std::to_string(l) + " ran other algorithms than layout 0");
        }
        if (!o.ok[r]) ++run.failed;
        for (size_t m = 0; m < run_metrics().size(); ++m) run.values[m][l] = o.metrics[r][m];
      }
      for (const auto& v : run.values) run.summaries.push_back(summarize(v));
      point.runs.push_back(std::move(run));
    }
    compare_groups(point, spec.layouts);
  }
  return result;
}

namespace {

nlohmann::json summary_json(const Summary& s) {
  auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"n", s.n},
          {"mean", finite(s.mean)},
          {"ci95", {finite(s.ci_lo), finite(s.ci_hi)}},
          {"sd", finite(s.sd)},
          {"min", finite(s.min)},
          {"q1", finite(s.q1)},
          {"median", finite(s.median)},
          {"q3", finite(s.q3)},
          {"max", finite(s.max)}};
}

nlohmann::json assignment_json(const std::vector<KeyOverride>& assignment) {
  nlohmann::json out = nlohmann::json::object();
  for (const KeyOverride& o : assignment) out[o.path] = o.value;
  return out;
}

std::string f4(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}
std::string f2(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string with_ci(const Summary& s, bool four) {
  if (s.n == 0) return "—";
  auto f = four ? f4 : f2;
  return f(s.mean) + " [" + f(s.ci_lo) + ", " + f(s.ci_hi) + "]";
}

}  // namespace

nlohmann::json sweep_json(const SweepResult& result) {
  const SweepSpec& spec = result.spec;
  nlohmann::json vary = nlohmann::json::array();
  for (const VaryAxis& a : spec.vary) vary.push_back({{"key", a.key}, {"values", a.values}});
  nlohmann::json points = nlohmann::json::array();
  std::vector<std::string> sampled = {"posterior_final", "sensing_path_length_m", "iterations"};
  if (spec.network) sampled.insert(sampled.end(), network_metrics().begin(), network_metrics().end());
  for (const SweepPoint& p : result.points) {
    nlohmann::json runs = nlohmann::json::array();
    for (const SweepRun& r : p.runs) {
      nlohmann::json metrics = nlohmann::json::object(), samples = nlohmann::json::object();
      for (size_t m = 0; m < run_metrics().size(); ++m) metrics[run_metrics()[m].name] = summary_json(r.summaries[m]);
      for (const std::string& name : sampled) {
        nlohmann::json values = nlohmann::json::array();
        for (double v : r.values[metric_index(name)]) values.push_back(std::isfinite(v) ? nlohmann::json(v) : nullptr);
        samples[name] = values;
      }
      runs.push_back({{"label", r.label},
                      {"algorithm", r.algorithm},
                      {"waypoints_per_gap", r.waypoints_per_gap},
                      {"failed", r.failed},
                      {"wins", {{"posterior_final", r.wins_posterior}, {"sensing_path_length_m", r.wins_path}}},
                      {"metrics", metrics},
                      {"samples", samples}});
    }
    nlohmann::json paired = nlohmann::json::array();
    for (const PairedDifference& d : p.paired) {
      paired.push_back({{"a", d.a},
                        {"b", d.b},
                        {"metric", d.metric},
                        {"a_minus_b", summary_json(d.difference)},
                        {"a_lower", d.a_better}});
    }
    points.push_back({{"set", assignment_json(p.assignment)},
                      {"runs", runs},
                      {"paired", paired},
                      {"ties_posterior", p.ties_posterior}});
  }
  return {{"scenario", spec.scenario_path},
          {"layouts", spec.layouts},
          {"seed", spec.seed},
          {"random_depths", to_string(spec.random)},
          {"mode", spec.network ? "network" : "reference"},
          {"set", assignment_json(spec.fixed)},
          {"vary", vary},
          {"points", points}};
}

std::string sweep_markdown(const SweepResult& result) {
  const SweepSpec& spec = result.spec;
  std::ostringstream out;
  out << "# Sweep of " << spec.scenario_path << "\n\n"
      << spec.layouts << " random initial layouts (" << to_string(spec.random)
      << " depths uniform in the water column, seed " << spec.seed << "), " << (spec.network ? "network" : "reference")
      << " mode. Means with 95 % confidence intervals (Student's t); wins: layouts where the run alone had the "
         "lowest value among the runs with the same V.\n\n";
  const size_t post = metric_index("posterior_final"), path = metric_index("sensing_path_length_m"),
               length = metric_index("path_length_m"), iters = metric_index("iterations"),
               conv = metric_index("converged"), bytes = metric_index("bytes_sent");
  for (const SweepPoint& p : result.points) {
    out << "## " << assignment_text(p.assignment) << "\n\n"
        << "| run | n | posterior error | path through sensing points (m) | path length (m) | iterations | converged | "
           "bytes sent |"
        << (spec.network ? " frames collided | simulated time (s) | simulated time to converge (s) |" : "")
        << " posterior wins | path wins |\n|---|---:|---:|---:|---:|---:|---:|---:|"
        << (spec.network ? "---:|---:|---:|" : "") << "---:|---:|\n";
    for (const SweepRun& r : p.runs) {
      out << "| " << r.label << " | " << r.summaries[post].n << " | " << with_ci(r.summaries[post], true) << " | "
          << with_ci(r.summaries[path], false) << " | " << with_ci(r.summaries[length], false) << " | "
          << with_ci(r.summaries[iters], false) << " | " << f2(r.summaries[conv].mean) << " | "
          << with_ci(r.summaries[bytes], false) << " | ";
      if (spec.network) {
        for (const char* name : {"frames_collided", "sim_time_s", "sim_time_converged_s"}) {
          out << with_ci(r.summaries[metric_index(name)], false) << " | ";
        }
      }
      out << r.wins_posterior << " | " << r.wins_path << " |\n";
    }
    if (!p.paired.empty()) {
      out << "\nPaired differences (a − b over the same layouts):\n\n| a | b | metric | mean [95 % CI] | a lower |\n"
             "|---|---|---|---:|---:|\n";
      for (const PairedDifference& d : p.paired) {
        out << "| " << d.a << " | " << d.b << " | " << d.metric << " | "
            << with_ci(d.difference, d.metric.rfind("posterior", 0) == 0) << " | " << d.a_better << " |\n";
      }
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::pair<std::string, std::string>> sweep_figures(const SweepResult& result) {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::string> boxed = {"posterior_final", "sensing_path_length_m"};
  if (result.spec.network) boxed.insert(boxed.end(), {"bytes_sent", "sim_time_converged_s"});
  for (size_t p = 0; p < result.points.size(); ++p) {
    const SweepPoint& point = result.points[p];
    for (const std::string& name : boxed) {
      const size_t m = metric_index(name);
      std::vector<Box> boxes;
      for (const SweepRun& r : point.runs) {
        if (r.algorithm == "depth" && name != "posterior_final") continue;
        const Summary& s = r.summaries[m];
        if (s.n == 0) continue;
        boxes.push_back({r.label, s.min, s.q1, s.median, s.q3, s.max, s.mean});
      }
      out.emplace_back("box_" + name + "_" + std::to_string(p + 1) + ".svg",
                       box_plot_svg(run_metrics()[m].label +
                                        (point.assignment.empty() ? "" : ": " + assignment_text(point.assignment)) +
                                        " (" + std::to_string(result.spec.layouts) + " layouts)",
                                    run_metrics()[m].label, boxes));
    }
  }
  if (result.spec.vary.empty()) return out;
  const VaryAxis& axis = result.spec.vary.front();
  if (!numeric_axis(axis)) {
    // Named values (a schedule, a codec): every point's runs side by side, one chart per metric.
    for (const std::string& name : boxed) {
      const size_t m = metric_index(name);
      std::vector<Box> boxes;
      for (const SweepPoint& point : result.points) {
        std::string values;
        for (const KeyOverride& o : point.assignment) values += (values.empty() ? "" : ", ") + o.value;
        for (const SweepRun& r : point.runs) {
          if (r.algorithm == "depth" && name == "sensing_path_length_m") continue;
          const Summary& s = r.summaries[m];
          if (s.n == 0) continue;
          boxes.push_back(
              {point.runs.size() > 1 ? values + ": " + r.label : values, s.min, s.q1, s.median, s.q3, s.max, s.mean});
        }
      }
      std::string keys;
      for (const VaryAxis& a : result.spec.vary) keys += (keys.empty() ? "" : " × ") + a.key;
      out.emplace_back("boxes_" + name + ".svg", box_plot_svg(run_metrics()[m].label + " by " + keys + " (" +
                                                                  std::to_string(result.spec.layouts) + " layouts)",
                                                              run_metrics()[m].label, boxes));
    }
    return out;
  }
  // Along the first varied axis, when its values are numbers: one series per run (and per value
  // of the other axes).
  std::vector<double> xs;
  for (const std::string& v : axis.values) xs.push_back(*strict_number(v));
  const size_t stride = result.points.size() / axis.values.size();
  std::vector<std::string> lined = {"posterior_final", "sensing_path_length_m", "path_length_m", "iterations"};
  if (result.spec.network) lined.insert(lined.end(), network_metrics().begin(), network_metrics().end());
  for (const std::string& name : lined) {
    const size_t m = metric_index(name);
    std::vector<Series> series;
    for (size_t rest = 0; rest < stride; ++rest) {
      const SweepPoint& first = result.points[rest];
      for (size_t r = 0; r < first.runs.size(); ++r) {
        Series s;
        s.name = first.runs[r].label;
        std::vector<KeyOverride> others(first.assignment.begin() + 1, first.assignment.end());
        if (!others.empty()) s.name += " (" + assignment_text(others) + ")";
        for (size_t i = 0; i < xs.size(); ++i) {
          const SweepPoint& pt = result.points[i * stride + rest];
          if (r >= pt.runs.size()) continue;
          const Summary& sum = pt.runs[r].summaries[m];
          s.x.push_back(xs[i]);
          s.y.push_back(sum.n ? sum.mean : kNaN);
          s.lo.push_back(sum.n ? sum.ci_lo : kNaN);
          s.hi.push_back(sum.n ? sum.ci_hi : kNaN);
        }
        series.push_back(std::move(s));
      }
    }
    out.emplace_back("line_" + name + ".svg",
                     line_plot_svg(run_metrics()[m].label + " against " + axis.key + " (mean, 95 % CI)", axis.key,
                                   run_metrics()[m].label, series));
  }
  return out;
}

std::string write_sweep(const SweepResult& result, const std::string& out_dir) {
  const nlohmann::json json = sweep_json(result);
  const std::string md = sweep_markdown(result);
  const auto figures = sweep_figures(result);
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path dir(out_dir);
  write_file_atomically((dir / "sweep.json").string(), json.dump(1) + "\n");
  write_file_atomically((dir / "sweep.md").string(), md);
  for (const auto& [name, svg] : figures) write_file_atomically((dir / name).string(), svg);
  return md;
}

}  // namespace aquapath::core
