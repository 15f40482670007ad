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
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "core/agent.h"
#include "core/messages.h"
#include "core/report.h"

namespace aquapath::core {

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

  /// {"totals": {...}, "by_node": [{"node": id, ...}] (ascending id), "by_type": {"Ack": {...}},
  ///  "by_phase": {"setup": {...}, "traversal": {...}} (both always present),
  ///  "cells": [{"node", "type", "phase", ...}]}; each {...} has LedgerTotals' five keys.
  nlohmann::json breakdown() const;

 private:
  using Key = std::tuple<NodeId, std::string, Phase>;
  std::map<Key, LedgerTotals> cells_;
};

}  // namespace aquapath::core
