#include "core/net/ledger.h"

namespace aquapath::core {

LedgerTotals& operator+=(LedgerTotals& sum, const LedgerTotals& t) {
  sum.bytes_sent += t.bytes_sent;
  sum.frames_sent += t.frames_sent;
  sum.frames_delivered += t.frames_delivered;
  sum.frames_lost += t.frames_lost;
  sum.frames_collided += t.frames_collided;
  return sum;
}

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

void Ledger::record_reception(NodeId receiver, const std::string& type, Phase phase, RxOutcome outcome) {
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
  for (const auto& [key, cell] : cells_) sum += cell;
  return sum;
}

LedgerTotals Ledger::node_totals(NodeId node) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<0>(key) == node) sum += cell;
  }
  return sum;
}

LedgerTotals Ledger::type_totals(const std::string& type) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<1>(key) == type) sum += cell;
  }
  return sum;
}

LedgerTotals Ledger::phase_totals(Phase phase) const {
  LedgerTotals sum;
  for (const auto& [key, cell] : cells_) {
    if (std::get<2>(key) == phase) sum += cell;
  }
  return sum;
}

}  // namespace aquapath::core
