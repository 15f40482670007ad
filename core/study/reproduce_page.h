#pragma once
/// What `aquapath-sim reproduce` writes: DIR/index.html (self-contained: inline SVG, inline CSS,
/// no script, no network), DIR/report.md and DIR/reproduce.json with the same content, and each
/// figure as DIR/figures/NAME.svg.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/study/experiments.h"

namespace aquapath::core {

/// One invocation of reproduce.
struct ReproduceRun {
  std::vector<ExperimentResult> results;
  std::vector<NotSetUp> not_set_up;
  std::string command;  ///< how it was run
  int jobs = 1;
  double seconds = 0.0;  ///< wall time of the whole run
};

/// reproduce.json: per experiment the thesis' setup, thesis vs ours per cell with the difference,
/// the verdicts, the trends and claims with their evidence, the figure names.
nlohmann::json reproduce_json(const ReproduceRun& run);
/// report.md.
std::string reproduce_markdown(const ReproduceRun& run);
/// index.html.
std::string reproduce_html(const ReproduceRun& run);
/// Writes the three files and the figures (each atomically); throws std::domain_error before
/// writing anything if a number is not finite where the JSON needs one.
void write_reproduce(const ReproduceRun& run, const std::string& out_dir);

}  // namespace aquapath::core
