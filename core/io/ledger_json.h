#pragma once
/// The ledger as the report's `ledger_breakdown`.

#include <nlohmann/json.hpp>

#include "core/net/ledger.h"

namespace aquapath::core {

/// {"totals": {...}, "by_node": [{"node": id, ...}] (ascending id), "by_type": {"Ack": {...}},
///  "by_phase": {"setup": {...}, "traversal": {...}} (both always present),
///  "cells": [{"node", "type", "phase", ...}]}; each {...} has LedgerTotals' five keys.
nlohmann::json ledger_breakdown(const Ledger& ledger);

}  // namespace aquapath::core
