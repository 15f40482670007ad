// libFuzzer target: the scenario parser. Any YAML text either parses into a scenario or is
// refused with a ScenarioError naming the key; anything else (another exception, a crash, a
// sanitizer report, a hang) is a defect (issue 13).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/io/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const aquapath::core::Scenario s = aquapath::core::parse_scenario(text, "fuzz.yaml");
    // What run.sh and the node processes derive from a scenario must hold too.
    if (s.waypoints_per_gap >= 0) (void)aquapath::core::with_waypoints_per_gap(s, s.waypoints_per_gap);
  } catch (const aquapath::core::ScenarioError&) {
    // the clean refusal
  }
  return 0;
}
