/// aquapath-sim: runs a scenario's algorithms in one process and writes the report.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <nlohmann/json.hpp>

#include "core/io/outputs.h"
#include "core/io/scenario.h"
#include "core/model/posterior.h"
#include "core/run/network_runner.h"
#include "core/run/roles.h"
#include "core/run/runner.h"
#include "core/study/experiments.h"
#include "core/study/reproduce_page.h"
#include "core/study/sweep.h"
#include "idl/wire.h"

namespace {

namespace core = aquapath::core;

/// The values of --algorithm.
const std::vector<std::string> kAlgorithms = {"depth", "adaptive", "voronoi", "tanbug", "all"};

int run_command(const std::string& scenario_path, const std::string& algorithm, const std::string& mode,
                const std::string& out_dir, bool quiet) {
  const core::Scenario scenario = core::load_scenario(scenario_path);
  const core::Algorithm alg = algorithm.empty() ? scenario.algorithm : core::parse_algorithm(algorithm, "--algorithm");
  // SCENARIO.md: network is the default when the scenario has a channel section.
  const bool network = mode == "network" || (mode.empty() && scenario.channel.has_value());
  auto log = spdlog::get("aquapath-sim");
  const core::ProgressFn progress = [&](const std::string& name, const core::IterationRecord& r) {
    if (!quiet) {
      log->info("{} iteration {:4d}  objective {:.6g}  largest move {:.3f} m  posterior {:.4f}", name, r.iteration,
                r.objective, r.largest_move_m, r.posterior);
    }
  };
  const core::Report report = network ? core::run_network(scenario, alg, aquapath::wire::cdr_size)
                                      : core::run_reference(scenario, alg, progress);
  std::cout << core::write_outputs(report, scenario, alg, out_dir);
  std::cout << "report: " << (std::filesystem::path(out_dir) / "report.json").string() << "\n";
  bool ok = true;
  for (const auto& r : report.runs) ok = ok && r.status == "ok";
  return ok ? 0 : 3;
}

/// A progress bar on stderr, shown once a job has taken more than a second.
class ProgressBar {
 public:
  explicit ProgressBar(std::string what) : what_(std::move(what)), start_(Clock::now()) {}
  ~ProgressBar() {
    if (shown_) std::fprintf(stderr, "\n");
  }
  void update(size_t done, size_t total) {
    const double elapsed = seconds(Clock::now() - start_);
    if (elapsed < 1.0 || (done < total && elapsed - last_ < 0.2)) return;
    last_ = elapsed;
    shown_ = true;
    const int width = 30;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    const double eta = done ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %.1f s, %.0f s left ", what_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total, elapsed, eta);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
  std::string what_;
  Clock::time_point start_;
  double last_ = 0.0;
  bool shown_ = false;
};

/// For the many-run commands: the posterior error allocates a few MB per evaluation, which glibc
/// maps and unmaps each time (a quarter of a sweep's CPU went to the kernel); keep freed blocks
/// for reuse instead. Not for `run`: its reports stay as they were, to the byte.
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
#endif
}

/// The options of `sweep`.
struct SweepOptions {
  std::string scenario;
  int layouts = 100;
  std::uint64_t seed = 1;
  std::vector<std::string> vary;
  int jobs = 1;
  std::string out = "out/sweep";
  std::string mode = "reference";
  std::string algorithm;
  std::string random = "sensors";
};

int sweep_command(const SweepOptions& o) {
  keep_freed_memory();
  core::SweepSpec spec;
  spec.scenario_path = o.scenario;
  spec.layouts = o.layouts;
  spec.seed = o.seed;
  for (const std::string& v : o.vary) spec.vary.push_back(core::parse_vary(v));
  spec.jobs = o.jobs;
  spec.network = o.mode == "network";
  spec.payload_bytes = aquapath::wire::cdr_size;
  if (!o.algorithm.empty()) spec.algorithm = core::parse_algorithm(o.algorithm, "--algorithm");
  spec.random = core::parse_random_depths(o.random, "--random");
  const auto start = std::chrono::steady_clock::now();
  core::SweepResult result;
  {
    ProgressBar bar("sweep");
    result = core::run_sweep(spec, [&](size_t done, size_t total) { bar.update(done, total); });
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << core::write_sweep(result, o.out);
  std::printf("sweep: %zu points x %d layouts in %.1f s with %d jobs; %s\n", result.points.size(), o.layouts, elapsed,
              o.jobs, (std::filesystem::path(o.out) / "sweep.json").string().c_str());
  return 0;
}

/// The experiments' folder when --experiments is not given: deploy/experiments of a source tree
/// (the working folder), else the installed copy, <prefix>/share/aquapath/experiments, found from
/// this executable's own path (<prefix>/bin/aquapath-sim), wherever the prefix is.
std::string default_experiments() {
  const std::string tree = "deploy/experiments";
  if (std::filesystem::is_directory(tree)) return tree;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return tree;
  const std::filesystem::path installed = exe.parent_path().parent_path() / AQUAPATH_INSTALL_DATADIR / "experiments";
  return std::filesystem::is_directory(installed) ? installed.string() : tree;  // the error names the tree's
}

/// The options of `reproduce`.
struct ReproduceOptions {
  std::string out = "out/reproduce";
  std::string experiments = default_experiments();
  std::vector<std::string> only;
  int jobs = 1;
  int layouts = 0;
};

int reproduce_command(const ReproduceOptions& o, const std::string& command) {
  keep_freed_memory();
  // Every definition is loaded and checked before anything runs.
  const std::vector<core::Experiment> experiments = core::load_experiments(o.experiments, o.only);
  core::ReproduceRun run;
  run.not_set_up = core::load_not_set_up(o.experiments);
  run.command = command;
  run.jobs = o.jobs;
  core::ReproduceOptions options{o.jobs, o.layouts, aquapath::wire::cdr_size};
  const auto start = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  for (size_t i = 0; i < experiments.size(); ++i) {
    const auto began = std::chrono::steady_clock::now();
    core::ExperimentResult result;
    {
      ProgressBar bar("reproduce " + std::to_string(i + 1) + "/" + std::to_string(experiments.size()) + " " +
                      experiments[i].id);
      result =
          core::run_experiment(experiments[i], options, [&](size_t done, size_t total) { bar.update(done, total); });
    }
    result.seconds = since(began);
    std::printf("%-24s %-17s %6.1f s  %s\n", experiments[i].id.c_str(), result.verdict.c_str(), result.seconds,
                result.summary.c_str());
    std::fflush(stdout);
    run.results.push_back(std::move(result));
  }
  run.seconds = since(start);
  core::write_reproduce(run, o.out);
  std::printf("reproduce: %zu experiments in %.1f s; %s\n", run.results.size(), run.seconds,
              (std::filesystem::path(o.out) / "index.html").string().c_str());
  return 0;
}

int compare_reports(const std::string& a_path, const std::string& b_path, const std::vector<std::string>& ignore) {
  // Runs must agree key by key (layouts, paths, ledger, simulated time, ...); top-level keys
  // such as the processes a distributed run lists are not compared.
  auto load = [](const std::string& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  };
  const nlohmann::json a = load(a_path), b = load(b_path);
  const auto& ra = a.at("runs");
  const auto& rb = b.at("runs");
  int differences = 0;
  if (ra.size() != rb.size()) {
    std::cout << "runs: " << ra.size() << " vs " << rb.size() << "\n";
    return 1;
  }
  for (size_t i = 0; i < ra.size(); ++i) {
    for (const auto& [key, value] : rb[i].items()) {
      if (std::find(ignore.begin(), ignore.end(), key) != ignore.end()) continue;
      if (!ra[i].contains(key) || ra[i][key] != value) {
        std::cout << "run " << i << " (" << rb[i].value("algorithm", "?") << "): " << key << " differs\n";
        ++differences;
      }
    }
  }
  std::cout << (differences ? "reports differ" : "reports agree") << "\n";
  return differences ? 1 : 0;
}

int roles_command(const std::string& scenario_path, const std::string& algorithm) {
  const core::Scenario scenario = core::load_scenario(scenario_path);
  const core::Algorithm alg = algorithm.empty() ? scenario.algorithm : core::parse_algorithm(algorithm, "--algorithm");
  for (core::Role role : core::roles_of(alg)) std::cout << core::to_string(role) << "\n";
  return 0;
}

int posterior_command(const std::string& scenario_path, bool as_json) {
  const core::Scenario scenario = core::load_scenario(scenario_path);
  const core::PosteriorError posterior(scenario.column, scenario.covariance);
  const double with_robot = posterior.mean(scenario.layout.nodes());
  const double sensors_only = posterior.mean(scenario.layout.sensors);
  // JSON has no NaN or Infinity (nlohmann would print null): refuse rather than print one.
  if (!std::isfinite(with_robot) || !std::isfinite(sensors_only)) {
    throw std::runtime_error("posterior: the posterior error is not a finite number");
  }
  if (as_json) {
    const nlohmann::json j{{"with_robot", with_robot}, {"sensors_only", sensors_only}};
    core::require_no_null(j, "posterior");
    std::cout << j.dump() << "\n";
  } else {
    std::printf("posterior error: %.6f with the robot's waypoints, %.6f sensors only\n", with_robot, sensors_only);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("aquapath-sim");
  log->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");

  CLI::App app{"aquapath-sim: underwater robot path planning through a network of depth-adjustable sensors"};
  app.require_subcommand(1);

  std::string scenario_path, algorithm, mode, out_dir = "out";
  bool quiet = false, as_json = false;
  auto* run = app.add_subcommand("run", "run a scenario's algorithms and write DIR/report.json");
  run->add_option("scenario", scenario_path, "scenario YAML (see docs/scenario.md)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--algorithm", algorithm,
                  "depth | adaptive | voronoi | tanbug | all (default: the scenario's `algorithm`)")
      ->check(CLI::IsMember(kAlgorithms));
  run->add_option("--mode", mode,
                  "reference: the algorithms on the model, no channel; network: the protocols over the simulated "
                  "acoustic channel (default when the scenario has a `channel` section)")
      ->check(CLI::IsMember({"reference", "network"}));
  run->add_option("--out", out_dir, "output folder (default: out)");
  run->add_flag("--quiet", quiet, "no progress on stderr");

  auto* post = app.add_subcommand("posterior", "posterior error of the scenario's initial layout");
  post->add_option("scenario", scenario_path, "scenario YAML")->required()->check(CLI::ExistingFile);
  post->add_flag("--json", as_json, R"(print {"with_robot": …, "sensors_only": …})");

  auto* ids = app.add_subcommand("sensor-ids", "print the ids of the scenario's present sensors (for deploy/run.sh)");
  ids->add_option("scenario", scenario_path, "scenario YAML")->required()->check(CLI::ExistingFile);

  auto* roles = app.add_subcommand("roles",
                                   "print the roles a run needs, one a line: sensor, planner, robot "
                                   "(for deploy/run.sh)");
  roles->add_option("scenario", scenario_path, "scenario YAML")->required()->check(CLI::ExistingFile);
  roles->add_option("--algorithm", algorithm, "as for run (default: the scenario's `algorithm`)")
      ->check(CLI::IsMember(kAlgorithms));
  bool markdown = false;
  auto* keys =
      app.add_subcommand("scenario-keys", "print every scenario key: type, default, accepted values, unit, meaning");
  keys->add_flag("--markdown", markdown, "as the Markdown table of docs/scenario.md");

  SweepOptions sw;
  auto* sweep =
      app.add_subcommand("sweep",
                         "run every algorithm on N random initial layouts (optionally over a grid of scenario "
                         "keys); write DIR/sweep.json, sweep.md and plots");
  sweep->add_option("scenario", sw.scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  sweep->add_option("--layouts", sw.layouts, "random initial layouts per grid point (default 100)")
      ->check(CLI::Range(1, 10000000));
  sweep->add_option("--seed", sw.seed, "seed of the layouts (default 1)");
  sweep
      ->add_option("--vary", sw.vary,
                   "KEY=FROM:TO:STEP, KEY=V1,V2,… or KEY=* (every choice of a named-choice key); repeat for a grid")
      ->take_all();
  sweep->add_option("--jobs", sw.jobs, "worker threads (default 1); the results do not depend on it")
      ->check(CLI::Range(1, 1024));
  sweep->add_option("--out", sw.out, "output folder (default out/sweep)");
  sweep->add_option("--mode", sw.mode, "reference (default) | network (bytes on air and simulated time)")
      ->check(CLI::IsMember({"reference", "network"}));
  sweep->add_option("--algorithm", sw.algorithm, "as for run (default: the scenario's `algorithm`)")
      ->check(CLI::IsMember(kAlgorithms));
  sweep->add_option("--random", sw.random,
                    "which initial depths are drawn uniformly in the column: sensors (default) | nodes (sensors and "
                    "waypoints) | none");

  ReproduceOptions rp;
  auto* reproduce = app.add_subcommand(
      "reproduce",
      "run the thesis' chapter 5 experiments (deploy/experiments/); write DIR/index.html, report.md and "
      "reproduce.json");
  reproduce->add_option("--out", rp.out, "output folder (default out/reproduce)");
  reproduce->add_option("--only", rp.only, "run only these experiment ids")->take_all();
  reproduce->add_option("--jobs", rp.jobs, "worker threads (default 1)")->check(CLI::Range(1, 1024));
  reproduce->add_option("--experiments", rp.experiments,
                        "folder of experiment definitions (default deploy/experiments, or an installed "
                        "aquapath's <prefix>/share/aquapath/experiments)");
  reproduce
      ->add_option("--layouts", rp.layouts,
                   "claims over at most this many random layouts (a quick check; default: as each experiment says)")
      ->check(CLI::Range(1, 10000000));

  std::string report_a, report_b;
  auto* cmp =
      app.add_subcommand("compare-reports", "exit 0 when two report.json have the same runs (the system tests' check)");
  cmp->add_option("a", report_a, "report.json")->required()->check(CLI::ExistingFile);
  cmp->add_option("b", report_b, "report.json")->required()->check(CLI::ExistingFile);
  std::vector<std::string> ignore_keys;
  cmp->add_option("--ignore", ignore_keys, "run keys not to compare");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or value exits 2, as a bad scenario does (not CLI11's numbers).
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*run) return run_command(scenario_path, algorithm, mode, out_dir, quiet);
    if (*post) return posterior_command(scenario_path, as_json);
    if (*cmp) return compare_reports(report_a, report_b, ignore_keys);
    if (*sweep) return sweep_command(sw);
    if (*reproduce) {
      std::string command = "aquapath-sim";
      for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
      return reproduce_command(rp, command);
    }
    if (*keys) {
      std::cout << core::scenario_keys_table(markdown);
      return 0;
    }
    if (*ids) {
      const core::Scenario scenario = core::load_scenario(scenario_path);
      for (int id : scenario.layout.sensor_ids) std::cout << id << "\n";
      return 0;
    }
    if (*roles) return roles_command(scenario_path, algorithm);
  } catch (const core::ScenarioError& e) {
    log->error("bad scenario: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 1;
  }
  return 0;
}
