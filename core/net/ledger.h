#pragma once
/// The ledger of the acoustic medium (DESIGN.md "The acoustic channel"): bytes and frames sent,
/// delivered, lost and collided, per node, per message type and per phase. One ledger per run of
/// an algorithm, so the per-algorithm view is the report's list of runs.
///
/// Attribution: bytes_sent and frames_sent count once per transmission, on the sender's node;
/// frames_delivered, frames_lost and frames_collided count once per intended reception (the
/// addressee, or every node in range of a broadcast), on the receiver's node. Hence
/// delivered + lost + collided need not equal frames_sent.

#include <cstddef>
#include <map>
#include <string>
#include <tuple>

#include "core/net/agent.h"
#include "core/net/messages.h"

namespace aquapath::core {

/// Bytes and frames on the acoustic medium (zero where a run used no channel).
struct LedgerTotals {
  long long bytes_sent = 0;
  long long frames_sent = 0;
  long long frames_delivered = 0;
  long long frames_lost = 0;
  long long frames_collided = 0;
};
LedgerTotals& operator+=(LedgerTotals& sum, const LedgerTotals& t);
inline bool operator==(const LedgerTotals& a, const LedgerTotals& b) {
  return a.bytes_sent == b.bytes_sent && a.frames_sent == b.frames_sent && a.frames_delivered == b.frames_delivered &&
         a.frames_lost == b.frames_lost && a.frames_collided == b.frames_collided;
}

/// "setup" or "traversal", the ledger's name of a phase.
const char* phase_name(Phase phase);

/// How one intended reception ended.
enum class RxOutcome { kDelivered, kLost, kCollided };

/// Counts of the medium, kept in cells (node, message type, phase) in a deterministic order.
class Ledger {
 public:
  /// One transmission of `bytes` (overhead included) by `sender`.
  void record_sent(NodeId sender, const std::string& type, Phase phase, std::size_t bytes);
  /// One intended reception at `receiver` and how it ended.
  void record_reception(NodeId receiver, const std::string& type, Phase phase, RxOutcome outcome);

  /// Sums over every cell (the report's `ledger`).
  LedgerTotals totals() const;
  /// Sums over the cells of one node / one message type / one phase.
  LedgerTotals node_totals(NodeId node) const;
  LedgerTotals type_totals(const std::string& type) const;
  LedgerTotals phase_totals(Phase phase) const;

  /// One cell of the ledger: (node, message type, phase).
  using Key = std::tuple<NodeId, std::string, Phase>;
  /// Every cell, in (node, type, phase) order.
  const std::map<Key, LedgerTotals>& cells() const { return cells_; }

 private:
  std::map<Key, LedgerTotals> cells_;
};

}  // namespace aquapath::core
