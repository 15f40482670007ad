#pragma once
/// The acoustic channel model (DESIGN.md "The acoustic channel"): airtime, propagation delay,
/// range and frame loss behind a small interface, as ns-3 keeps a UanPropModel behind
/// GetPathLossDb / GetDelay. Pure and deterministic: the only state is the seeded generator.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>

#include "core/geometry/interval.h"
#include "core/geometry/quanta.h"

namespace aquapath::core {

/// Frame-loss model of the acoustic channel.
enum class LossModel { kNone, kFixed, kSnr };

/// How frames are encoded on air (core/net/codec.h).
enum class Codec { kCdr, kPacked };

/// The acoustic channel (SCENARIO.md `channel`); used by the network mode.
struct ChannelConfig {
  bool ideal = false;  ///< infinite rate, zero delay, unlimited range, no loss
  double bit_rate_bps = 300.0;
  int frame_overhead_bytes = 8;  ///< preamble, header, CRC per frame
  double sound_speed_mps = 1500.0;
  double range_m = 40.0;
  LossModel loss = LossModel::kNone;
  double loss_probability = 0.0;   ///< for `fixed`
  double carrier_khz = 30.0;       ///< for `snr`: Thorp absorption at this carrier (the thesis' modem)
  double source_level_db = 170.0;  ///< for `snr`: dB re 1 µPa at 1 m
  double noise_level_db = 70.0;    ///< for `snr`: dB re 1 µPa in the band
  double snr_threshold_db = 10.0;  ///< for `snr`: SNR at which half the frames are lost
  Codec codec = Codec::kCdr;       ///< cdr: air time of the CDR sample; packed: the bit-packed frame
  /// The quantum x travels in (core/geometry/quanta.h): the wire carries 0 … 65535 of them, so the
  /// default decimetre reaches 6553.5 m; a longer layout takes a coarser one. Not a property of
  /// the medium but of the run's frames; it lives here as the scenario key `channel.x_quantum_m`.
  double x_quantum_m = kDefaultXQuantum_m;
};

/// What validate(ChannelConfig) accepts, field by field; the scenario key table documents these.
namespace channel_limits {
inline constexpr Interval kBitRate_bps = Interval::above(0.0);                    ///< bit_rate_bps
inline constexpr Interval kFrameOverhead_bytes = Interval::closed(0.0, 65535.0);  ///< frame_overhead_bytes
inline constexpr Interval kSoundSpeed_mps = Interval::above(0.0);                 ///< sound_speed_mps
/// > 0: a channel over which no two nodes apart can ever hear each other is a mistake;
/// unlimited range is `ideal`.
inline constexpr Interval kRange_m = Interval::above(0.0);                ///< range_m
inline constexpr Interval kLossProbability = Interval::closed(0.0, 1.0);  ///< loss_probability
/// Acoustic modems' carriers: 0.1 … 1000 kHz (Thorp's formula is fitted below ~50 kHz).
inline constexpr Interval kCarrier_khz = Interval::closed(0.1, 1000.0);  ///< carrier_khz
/// 1 cm (the depth quantum) … 10 m, which reaches 655.35 km (32 767 sensors, the most ids, 15 m
/// apart take 491.5 km).
inline constexpr Interval kXQuantum_m = Interval::closed(0.01, 10.0);  ///< x_quantum_m
}  // namespace channel_limits

/// The first field of `config` that cannot be used (name, value, what is accepted), or nullopt.
/// Every field is checked, whatever `ideal` and `loss` select, so that one rule holds everywhere.
std::optional<FieldError> validate(const ChannelConfig& config);

/// Thorp's absorption, dB/km, at `f_khz`:
/// 0.11 f²/(1+f²) + 44 f²/(4100+f²) + 2.75e-4 f² + 0.003 (≈ 8.28 dB/km at 30 kHz); finite for
/// every finite f (|f| beyond 1e6 kHz is evaluated at 1e6 kHz).
double thorp_absorption_db_per_km(double f_khz);

/// Seconds a frame of `bytes` (overhead included) occupies a modem: bytes·8 / bit rate; 0 when ideal.
double airtime_s(const ChannelConfig& config, std::size_t bytes);
/// Propagation delay over `distance_m`: distance / sound speed; 0 when ideal.
double delay_s(const ChannelConfig& config, double distance_m);
/// True when a receiver `distance_m` away hears the sender (distance ≤ range_m; always when ideal).
bool in_range(const ChannelConfig& config, double distance_m);

/// The medium: what a frame costs in time, whether it reaches, and whether it survives.
class AcousticChannel {
 public:
  /// Throws std::invalid_argument naming the field when validate(config) fails.
  AcousticChannel(const ChannelConfig& config, std::uint64_t seed);

  /// The configuration the channel was built from.
  const ChannelConfig& config() const { return config_; }
  /// Seconds a frame of `bytes` (overhead included) occupies a modem: bytes·8 / bit rate; 0 when
  /// ideal.
  double airtime_s(std::size_t bytes) const;
  /// Propagation delay over `distance_m`: distance / sound speed; 0 when ideal.
  double delay_s(double distance_m) const;
  /// True when a receiver `distance_m` away hears the sender (distance ≤ range_m; always when
  /// ideal).
  bool in_range(double distance_m) const;
  /// Transmission loss, dB: 20 log10(d) (spherical spreading) + Thorp(carrier)·d/1000, d = max(d, 1
  /// m).
  double transmission_loss_db(double distance_m) const;
  /// Signal-to-noise ratio at the receiver, dB: source level − TL − noise level.
  double snr_db(double distance_m) const;
  /// Probability that a frame over `distance_m` is lost. none: 0; fixed: probability;
  /// snr: logistic in the SNR with a 1 dB scale, 1 / (1 + exp(SNR − threshold)), 50 % at the
  /// threshold; ideal: 0.
  double loss_probability(double distance_m) const;
  /// Draws a loss with probability `p`: one draw when 0 < p < 1; p ≤ 0 (or NaN) never and
  /// p ≥ 1 always lose without consuming a draw.
  bool lose(double p);
  /// A uniform number in [0, 1) from the top 53 bits of one raw mt19937_64 output, so the
  /// sequence is bit-identical across standard libraries (unlike std::uniform_real_distribution).
  double uniform01();

 private:
  ChannelConfig config_;
  std::mt19937_64 rng_;
};

}  // namespace aquapath::core
