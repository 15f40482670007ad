#include "core/io/ledger_json.h"

#include <map>
#include <string>

namespace aquapath::core {

namespace {
using nlohmann::json;

json counts(const LedgerTotals& t) {
  return {{"bytes_sent", t.bytes_sent},
          {"frames_sent", t.frames_sent},
          {"frames_delivered", t.frames_delivered},
          {"frames_lost", t.frames_lost},
          {"frames_collided", t.frames_collided}};
}
}  // namespace

json ledger_breakdown(const Ledger& ledger) {
  std::map<NodeId, LedgerTotals> by_node;
  std::map<std::string, LedgerTotals> by_type;
  std::map<Phase, LedgerTotals> by_phase{{Phase::kSetup, {}}, {Phase::kTraversal, {}}};
  json cells = json::array();
  for (const auto& [key, cell] : ledger.cells()) {
    const auto& [node, type, phase] = key;
    by_node[node] += cell;
    by_type[type] += cell;
    by_phase[phase] += cell;
    json c = counts(cell);
    c["node"] = node;
    c["type"] = type;
    c["phase"] = phase_name(phase);
    cells.push_back(std::move(c));
  }
  json nodes = json::array();
  for (const auto& [node, t] : by_node) {
    json n = counts(t);
    n["node"] = node;
    nodes.push_back(std::move(n));
  }
  json types = json::object();
  for (const auto& [type, t] : by_type) types[type] = counts(t);
  json phases = json::object();
  for (const auto& [phase, t] : by_phase) phases[phase_name(phase)] = counts(t);
  return {{"totals", counts(ledger.totals())},
          {"by_node", nodes},
          {"by_type", types},
          {"by_phase", phases},
          {"cells", cells}};
}

}  // namespace aquapath::core
