#include "core/ledger.h"

namespace aquapath::core {

namespace {
using nlohmann::json;

void add(LedgerTotals& sum, const LedgerTotals& t) {
  sum.bytes_sent += t.bytes_sent;
  sum.frames_sent += t.frames_sent;
  sum.frames_delivered += t.frames_delivered;
  sum.frames_lost += t.frames_lost;
  sum.frames_collided += t.frames_collided;
}

json counts(const LedgerTotals& t) {
  return {{"bytes_sent", t.bytes_sent},
          {"frames_sent", t.frames_sent},
          {"frames_delivered", t.frames_delivered},
          {"frames_lost", t.frames_lost},
          {"frames_collided", t.frames_collided}};
}

}  // namespace

const char* phase_name(Phase phase) {
  switch (phase) {
    case Phase::kSetup:
      return "setup";
    case Phase::kTraversal:
      return "traversal";
  }
  return "unknown";
}

void Ledger::record_sent(NodeId sender, const std::string& type, Phase phase, std::size_t bytes) {
  LedgerTotals& cell = cells_[Key{sender, type, phase}];
  cell.bytes_sent += static_cast<long long>(bytes);
  cell.frames_sent += 1;
}

void Ledger::record_reception(NodeId receiver, const std::string& type, Phase phase,
                              RxOutcome outcome) {
  LedgerTotals& cell = cells_[Key{receiver, type, phase}];
  switch (outcome) {
    case RxOutcome::kDelivered:
      cell.frames_delivered += 1;
      break;
    case RxOutcome::kLost:
      cell.frames_lost += 1;
      break;
    case RxOutcome::kCollided:
      cell.frames_collided += 1;
      break;
  }
}

LedgerTotals Ledger::totals() const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) add(sum, cell);
  return sum;
}

LedgerTotals Ledger::node_totals(NodeId node) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<0>(key) == node) add(sum, cell);
  }
  return sum;
}

LedgerTotals Ledger::type_totals(const std::string& type) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<1>(key) == type) add(sum, cell);
  }
  return sum;
}

LedgerTotals Ledger::phase_totals(Phase phase) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<2>(key) == phase) add(sum, cell);
  }
  return sum;
}

json Ledger::breakdown() const {
  std::map<NodeId, LedgerTotals> by_node;
  std::map<std::string, LedgerTotals> by_type;
  std::map<Phase, LedgerTotals> by_phase{{Phase::kSetup, {}}, {Phase::kTraversal, {}}};
  json cells = json::array();
  for (const auto& [key, cell] : cells_) {
    const auto& [node, type, phase] = key;
    add(by_node[node], cell);
    add(by_type[type], cell);
    add(by_phase[phase], cell);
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
  return {{"totals", counts(totals())},
          {"by_node", nodes},
          {"by_type", types},
          {"by_phase", phases},
          {"cells", cells}};
}

}  // namespace aquapath::core
