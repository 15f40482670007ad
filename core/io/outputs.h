#pragma once
/// Writes a run's files into its output folder: report.json (with `extra` keys merged in),
/// report.md, comparison.md for `all`, and one SVG per run. Shared by aquapath-sim and the
/// channel emulator, so both produce the same files.

#include <nlohmann/json.hpp>
#include <string>

#include "core/io/report.h"
#include "core/io/scenario.h"

namespace aquapath::core {

/// Writes the files (each atomically) and returns the text to print: the run table, and the
/// comparison table for `all`. Throws std::domain_error before writing anything if a number in
/// the report is not finite.
std::string write_outputs(const Report& report, const Scenario& scenario, Algorithm algorithm,
                          const std::string& out_dir, const nlohmann::json& extra = nlohmann::json::object());

}  // namespace aquapath::core
