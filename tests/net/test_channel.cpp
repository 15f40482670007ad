// The acoustic channel model and the ledger, as pure functions (no simulator).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "core/net/channel.h"
#include "core/net/ledger.h"

namespace aquapath::core {
namespace {

ChannelConfig snr_config() {
  ChannelConfig c;
  c.loss = LossModel::kSnr;
  c.carrier_khz = 30.0;
  c.source_level_db = 170.0;
  c.noise_level_db = 70.0;
  c.snr_threshold_db = 10.0;
  return c;
}

TEST(Channel, AirtimeIsBitsOverRate) {
  const AcousticChannel ch(ChannelConfig{}, 1);
  EXPECT_EQ(ch.airtime_s(38), 38 * 8 / 300.0);
  EXPECT_EQ(ch.airtime_s(0), 0.0);
}

TEST(Channel, DelayIsDistanceOverSoundSpeed) {
  const AcousticChannel ch(ChannelConfig{}, 1);
  EXPECT_EQ(ch.delay_s(30.0), 0.02);
  EXPECT_EQ(ch.delay_s(1500.0), 1.0);
}

TEST(Channel, RangeIsInclusive) {
  const AcousticChannel ch(ChannelConfig{}, 1);  // range 40 m
  EXPECT_TRUE(ch.in_range(0.0));
  EXPECT_TRUE(ch.in_range(40.0));
  EXPECT_FALSE(ch.in_range(40.000001));
  EXPECT_FALSE(ch.in_range(std::nan("")));
}

TEST(Channel, IdealIsInstantUnlimitedAndLossless) {
  ChannelConfig c;
  c.ideal = true;
  c.loss = LossModel::kFixed;
  c.loss_probability = 1.0;  // ignored by the ideal channel
  const AcousticChannel ch(c, 1);
  EXPECT_EQ(ch.airtime_s(1000), 0.0);
  EXPECT_EQ(ch.delay_s(1e6), 0.0);
  EXPECT_TRUE(ch.in_range(1e9));
  EXPECT_EQ(ch.loss_probability(1e9), 0.0);
}

TEST(Channel, LossModelsNoneAndFixed) {
  ChannelConfig c;
  EXPECT_EQ(AcousticChannel(c, 1).loss_probability(30.0), 0.0);
  c.loss = LossModel::kFixed;
  c.loss_probability = 0.3;
  EXPECT_EQ(AcousticChannel(c, 1).loss_probability(30.0), 0.3);
  EXPECT_EQ(AcousticChannel(c, 1).loss_probability(3000.0), 0.3);
}

TEST(Channel, ThorpAbsorptionAt30kHz) {
  // Hand evaluation of the formula at f = 30 kHz (f² = 900):
  // 0.11·900/901 + 44·900/5000 + 2.75e-4·900 + 0.003 = 0.109878 + 7.92 + 0.2475 + 0.003 = 8.280378
  // dB/km. (The brief's "≈ 7.8–8.0" is the low-frequency terms alone: this formula gives 8.28.)
  const double expected = 0.11 * 900.0 / 901.0 + 44.0 * 900.0 / 5000.0 + 2.75e-4 * 900.0 + 0.003;
  EXPECT_NEAR(thorp_absorption_db_per_km(30.0), expected, 1e-12);
  EXPECT_NEAR(thorp_absorption_db_per_km(30.0), 8.2804, 1e-4);
  // Absorption grows with frequency; ~1 dB/km near 10 kHz.
  EXPECT_NEAR(thorp_absorption_db_per_km(10.0), 1.19, 0.01);
  EXPECT_LT(thorp_absorption_db_per_km(10.0), thorp_absorption_db_per_km(30.0));
}

TEST(Channel, TransmissionLossIsSpreadingPlusAbsorption) {
  const AcousticChannel ch(snr_config(), 1);
  const double a = thorp_absorption_db_per_km(30.0);
  EXPECT_NEAR(ch.transmission_loss_db(1000.0), 60.0 + a, 1e-9);
  EXPECT_NEAR(ch.transmission_loss_db(10.0), 20.0 + a / 100.0, 1e-9);
  // Below the 1 m reference distance the spreading term is 0, not negative.
  EXPECT_NEAR(ch.transmission_loss_db(0.2), a / 1000.0, 1e-12);
  EXPECT_NEAR(ch.snr_db(1000.0), 170.0 - 60.0 - a - 70.0, 1e-9);
}

TEST(Channel, SnrLossIsLogisticAndGrowsWithDistance) {
  ChannelConfig c = snr_config();
  // Put the 50 % point at 1 km: SNR(1000 m) = threshold.
  c.source_level_db = c.noise_level_db + c.snr_threshold_db + 60.0 + thorp_absorption_db_per_km(30.0);
  const AcousticChannel ch(c, 1);
  EXPECT_NEAR(ch.loss_probability(1000.0), 0.5, 1e-9);
  // 1 dB scale: where the SNR is one dB above the threshold, 1/(1+e) of the frames are lost.
  for (double d : {300.0, 1000.0, 3000.0}) {
    EXPECT_NEAR(ch.loss_probability(d), 1.0 / (1.0 + std::exp(ch.snr_db(d) - c.snr_threshold_db)), 1e-15);
  }
  double previous = -1.0;
  for (double d : {1.0, 10.0, 100.0, 500.0, 900.0, 1000.0, 1100.0, 2000.0, 5000.0}) {
    const double q = ch.loss_probability(d);
    EXPECT_GT(q, previous) << "at " << d << " m";
    EXPECT_GE(q, 0.0);
    EXPECT_LE(q, 1.0);
    previous = q;
  }
  EXPECT_LT(ch.loss_probability(100.0), 1e-9);
  EXPECT_GT(ch.loss_probability(5000.0), 1.0 - 1e-9);
  // Far beyond: exp overflows; still a probability, never NaN.
  EXPECT_EQ(ch.loss_probability(1e12), 1.0);
  // Defaults (170 dB source, 70 dB noise, 10 dB threshold): essentially lossless within 40 m.
  EXPECT_LT(AcousticChannel(snr_config(), 1).loss_probability(40.0), 1e-20);
}

TEST(Channel, UniformUsesTheTop53BitsOfMt19937_64) {
  AcousticChannel ch(ChannelConfig{}, 42);
  std::mt19937_64 reference(42);
  for (int i = 0; i < 100; ++i) {
    const double u = ch.uniform01();
    EXPECT_EQ(u, static_cast<double>(reference() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Channel, LoseConsumesADrawOnlyWhenUncertain) {
  AcousticChannel a(ChannelConfig{}, 7);
  AcousticChannel b(ChannelConfig{}, 7);
  EXPECT_FALSE(a.lose(0.0));
  EXPECT_TRUE(a.lose(1.0));
  EXPECT_FALSE(a.lose(std::nan("")));
  EXPECT_EQ(a.uniform01(), b.uniform01());  // no draw was consumed above
}

TEST(Channel, LoseRateMatchesProbability) {
  // 100000 Bernoulli(0.3) draws: σ = sqrt(n p (1-p)) ≈ 145; accept ±4σ.
  AcousticChannel ch(ChannelConfig{}, 3);
  const int n = 100000;
  int lost = 0;
  for (int i = 0; i < n; ++i) lost += ch.lose(0.3) ? 1 : 0;
  const double sigma = std::sqrt(n * 0.3 * 0.7);
  EXPECT_NEAR(lost, n * 0.3, 4 * sigma);
}

TEST(Channel, BadConfigurationNamesTheField) {
  ChannelConfig c;
  c.bit_rate_bps = 0.0;
  try {
    AcousticChannel ch(c, 1);
    FAIL() << "accepted bit_rate_bps = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bit_rate_bps"), std::string::npos) << e.what();
  }
  c = ChannelConfig{};
  c.loss = LossModel::kFixed;
  c.loss_probability = 1.5;
  EXPECT_THROW(AcousticChannel(c, 1), std::invalid_argument);
  c = ChannelConfig{};
  c.sound_speed_mps = -1.0;
  EXPECT_THROW(AcousticChannel(c, 1), std::invalid_argument);
}

TEST(Ledger, AttributesSendsToSendersAndReceptionsToReceivers) {
  Ledger l;
  l.record_sent(1, "Ack", Phase::kSetup, 10);
  l.record_sent(1, "DepthUpdate", Phase::kTraversal, 40);
  l.record_reception(2, "Ack", Phase::kSetup, RxOutcome::kDelivered);
  l.record_reception(3, "Ack", Phase::kSetup, RxOutcome::kCollided);
  l.record_reception(2, "DepthUpdate", Phase::kTraversal, RxOutcome::kLost);
  const LedgerTotals t = l.totals();
  EXPECT_EQ(t.bytes_sent, 50);
  EXPECT_EQ(t.frames_sent, 2);
  EXPECT_EQ(t.frames_delivered, 1);
  EXPECT_EQ(t.frames_lost, 1);
  EXPECT_EQ(t.frames_collided, 1);
  EXPECT_EQ(l.node_totals(1).frames_sent, 2);
  EXPECT_EQ(l.node_totals(1).frames_delivered, 0);
  EXPECT_EQ(l.node_totals(2).frames_delivered, 1);
  EXPECT_EQ(l.node_totals(2).frames_lost, 1);
  EXPECT_EQ(l.type_totals("Ack").bytes_sent, 10);
  EXPECT_EQ(l.phase_totals(Phase::kTraversal).bytes_sent, 40);
  EXPECT_EQ(l.phase_totals(Phase::kSetup).frames_collided, 1);
}

TEST(Ledger, PhaseNames) {
  EXPECT_STREQ(phase_name(Phase::kSetup), "setup");
  EXPECT_STREQ(phase_name(Phase::kTraversal), "traversal");
}

// Issue 13: f² overflowed beyond ~1.3e154 kHz (an infinite absorption, then a NaN loss probability).
TEST(Thorp, FiniteForEveryFiniteCarrier) {
  for (double f : {1e154, 1.3e154, 1e200, 1.7e308, -1.7e308}) {
    EXPECT_TRUE(std::isfinite(thorp_absorption_db_per_km(f))) << f;
  }
  EXPECT_DOUBLE_EQ(thorp_absorption_db_per_km(1e300), thorp_absorption_db_per_km(1e6));
  ChannelConfig c;
  c.loss = LossModel::kSnr;
  c.carrier_khz = 1000.0;  // the largest accepted: the loss probability is a probability
  const double p = AcousticChannel(c, 1).loss_probability(40.0);
  EXPECT_TRUE(p >= 0.0 && p <= 1.0) << p;
  c.carrier_khz = 1001.0;
  EXPECT_TRUE(validate(c).has_value());
  c.carrier_khz = 0.05;
  EXPECT_TRUE(validate(c).has_value());
}

}  // namespace
}  // namespace aquapath::core
