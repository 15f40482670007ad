#include "core/io/outputs.h"

#include <filesystem>

#include "core/io/figures.h"

namespace aquapath::core {

std::string write_outputs(const Report& report, const Scenario& scenario, Algorithm algorithm,
                          const std::string& out_dir, const nlohmann::json& extra) {
  nlohmann::json json = nlohmann::json::parse(to_json(report));  // throws first if a value is not finite
  for (const auto& [k, v] : extra.items()) json[k] = v;
  require_no_null(json, "report");
  const std::filesystem::path out(out_dir);
  std::filesystem::create_directories(out);
  std::string text = to_markdown(report);
  write_file_atomically((out / "report.md").string(), text);
  for (const auto& r : report.runs) {
    if (r.status != "ok") continue;
    const bool sweep = algorithm == Algorithm::kAll && !scenario.comparison_per_gap.empty() && r.algorithm != "depth";
    const std::string stem = r.algorithm + (sweep ? "_V" + std::to_string(r.waypoints_per_gap) : "");
    write_file_atomically((out / (stem + ".svg")).string(), layout_svg(r, scenario.column, scenario.covariance));
    // Network runs keep the sweep objective only (no per-iteration posterior): no history figure.
    const std::string history = r.mode == "network" ? std::string() : history_svg(r);
    if (!history.empty()) write_file_atomically((out / (stem + "_history.svg")).string(), history);
  }
  if (algorithm == Algorithm::kAll) {
    const std::string table = comparison_markdown(report);
    write_file_atomically((out / "comparison.md").string(), table);
    text += "\n" + table;
  }
  write_file_atomically((out / "report.json").string(), json.dump(2) + "\n");  // last: its presence means done
  return text;
}

}  // namespace aquapath::core
