// The ledger's breakdown as report.json carries it.
#include <gtest/gtest.h>

#include "core/io/ledger_json.h"

namespace aquapath::core {
namespace {

TEST(Ledger, BreakdownSumsToTotals) {
  Ledger l;
  const char* types[] = {"Ack", "DepthUpdate", "NextSensor"};
  for (int i = 0; i < 60; ++i) {
    const NodeId node = static_cast<NodeId>(1 + i % 4);
    const Phase phase = i % 3 == 0 ? Phase::kTraversal : Phase::kSetup;
    l.record_sent(node, types[i % 3], phase, 10 + i);
    l.record_reception(static_cast<NodeId>(1 + (i + 1) % 4), types[(i + 1) % 3], phase, static_cast<RxOutcome>(i % 3));
  }
  const nlohmann::json b = ledger_breakdown(l);
  const char* keys[] = {"bytes_sent", "frames_sent", "frames_delivered", "frames_lost", "frames_collided"};
  for (const char* k : keys) {
    long long by_node = 0, by_type = 0, by_phase = 0, by_cell = 0;
    for (const auto& n : b["by_node"]) by_node += n[k].get<long long>();
    for (const auto& [name, t] : b["by_type"].items()) by_type += t[k].get<long long>();
    for (const auto& [name, t] : b["by_phase"].items()) by_phase += t[k].get<long long>();
    for (const auto& c : b["cells"]) by_cell += c[k].get<long long>();
    const long long total = b["totals"][k].get<long long>();
    EXPECT_EQ(by_node, total) << k;
    EXPECT_EQ(by_type, total) << k;
    EXPECT_EQ(by_phase, total) << k;
    EXPECT_EQ(by_cell, total) << k;
  }
  EXPECT_EQ(b["totals"]["frames_sent"].get<long long>(), l.totals().frames_sent);
  EXPECT_EQ(b["by_node"].size(), 4u);
  EXPECT_EQ(b["by_node"][0]["node"].get<int>(), 1);  // ascending ids
  EXPECT_TRUE(b["by_phase"].contains("setup"));
  EXPECT_TRUE(b["by_phase"].contains("traversal"));
}

TEST(Ledger, EmptyBreakdownHasBothPhases) {
  const nlohmann::json b = ledger_breakdown(Ledger{});
  EXPECT_EQ(b["totals"]["bytes_sent"].get<long long>(), 0);
  EXPECT_EQ(b["by_phase"]["setup"]["frames_sent"].get<long long>(), 0);
  EXPECT_EQ(b["by_phase"]["traversal"]["frames_sent"].get<long long>(), 0);
  EXPECT_TRUE(b["by_node"].empty());
}

}  // namespace
}  // namespace aquapath::core
