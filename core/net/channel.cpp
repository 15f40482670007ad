#include "core/net/channel.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace aquapath::core {

std::optional<FieldError> validate(const ChannelConfig& c) {
  namespace lim = channel_limits;
  for (auto error : {check_field("bit_rate_bps", c.bit_rate_bps, lim::kBitRate_bps),
                     check_field("frame_overhead_bytes", c.frame_overhead_bytes, lim::kFrameOverhead_bytes),
                     check_field("sound_speed_mps", c.sound_speed_mps, lim::kSoundSpeed_mps),
                     check_field("range_m", c.range_m, lim::kRange_m),
                     check_field("loss.probability", c.loss_probability, lim::kLossProbability),
                     check_field("loss.carrier_khz", c.carrier_khz, lim::kCarrier_khz),
                     check_field("loss.source_level_db", c.source_level_db, Interval::any()),
                     check_field("loss.noise_level_db", c.noise_level_db, Interval::any()),
                     check_field("loss.snr_threshold_db", c.snr_threshold_db, Interval::any()),
                     check_field("x_quantum_m", c.x_quantum_m, lim::kXQuantum_m)}) {
    if (error) return error;
  }
  return std::nullopt;
}

double thorp_absorption_db_per_km(double f_khz) {
  // Far beyond any carrier (|f| > 1e6 kHz) f² would overflow near 1.3e154: evaluate at 1e6 kHz,
  // so that the absorption is finite for every finite input. In range the value is unchanged.
  constexpr double kMaxFormula_khz = 1e6;
  const double f = std::abs(f_khz) > kMaxFormula_khz ? kMaxFormula_khz : f_khz;
  const double f2 = f * f;
  return 0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003;
}

AcousticChannel::AcousticChannel(const ChannelConfig& config, std::uint64_t seed) : config_(config), rng_(seed) {
  if (auto bad = validate(config)) throw std::invalid_argument(describe(*bad, "channel"));
}

double airtime_s(const ChannelConfig& config, std::size_t bytes) {
  if (config.ideal) return 0.0;
  return static_cast<double>(bytes) * 8.0 / config.bit_rate_bps;
}

double delay_s(const ChannelConfig& config, double distance_m) {
  if (config.ideal) return 0.0;
  return distance_m / config.sound_speed_mps;
}

bool in_range(const ChannelConfig& config, double distance_m) {
  if (config.ideal) return true;
  return distance_m <= config.range_m;  // false for NaN
}

double AcousticChannel::airtime_s(std::size_t bytes) const { return core::airtime_s(config_, bytes); }

double AcousticChannel::delay_s(double distance_m) const { return core::delay_s(config_, distance_m); }

bool AcousticChannel::in_range(double distance_m) const { return core::in_range(config_, distance_m); }

double AcousticChannel::transmission_loss_db(double distance_m) const {
  // Spreading is only defined beyond the 1 m reference distance of the source level.
  const double d_m = std::max(distance_m, 1.0);
  return 20.0 * std::log10(d_m) + thorp_absorption_db_per_km(config_.carrier_khz) * d_m / 1000.0;
}

double AcousticChannel::snr_db(double distance_m) const {
  return config_.source_level_db - transmission_loss_db(distance_m) - config_.noise_level_db;
}

double AcousticChannel::loss_probability(double distance_m) const {
  if (config_.ideal) return 0.0;
  switch (config_.loss) {
    case LossModel::kNone:
      return 0.0;
    case LossModel::kFixed:
      return config_.loss_probability;
    case LossModel::kSnr:
      // exp overflows to inf far above the threshold: p = 0, never NaN.
      return 1.0 / (1.0 + std::exp(snr_db(distance_m) - config_.snr_threshold_db));
  }
  return 0.0;
}

bool AcousticChannel::lose(double p) {
  if (!(p > 0.0)) return false;
  if (p >= 1.0) return true;
  return uniform01() < p;
}

double AcousticChannel::uniform01() {
  const std::uint64_t raw = rng_();
  return static_cast<double>(raw >> 11) * 0x1.0p-53;
}

}  // namespace aquapath::core
