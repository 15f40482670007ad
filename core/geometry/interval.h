#pragma once
/// Accepted intervals of configuration fields, and the error that names a field outside its
/// interval: the vocabulary every layer's `validate` shares (geometry is the layer all of them use).

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

namespace aquapath::core {

/// An interval of the number line; an end is open or closed, an infinite end unbounded.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();  ///< lower end
  double hi = std::numeric_limits<double>::infinity();   ///< upper end
  bool lo_open = false;                                  ///< lo itself is excluded
  bool hi_open = false;                                  ///< hi itself is excluded

  /// Every number.
  static constexpr Interval any() { return {}; }
  /// (lo, ∞).
  static constexpr Interval above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  /// [lo, ∞).
  static constexpr Interval at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  /// [lo, hi].
  static constexpr Interval closed(double lo, double hi) { return {lo, hi, false, false}; }

  /// Whether `x` lies inside (false for NaN).
  bool contains(double x) const {
    const bool lo_ok = lo_open ? x > lo : x >= lo;
    const bool hi_ok = hi_open ? x < hi : x <= hi;
    return lo_ok && hi_ok;
  }
  /// Whether no end is bounded.
  bool unbounded() const { return std::isinf(lo) && std::isinf(hi); }
  /// "> 0", ">= 1", "[0, 1]", "any number".
  std::string text() const {
    auto num = [](double v) {
      std::ostringstream out;
      out << v;
      return out.str();
    };
    if (unbounded()) return "any number";
    if (std::isinf(hi)) return (lo_open ? "> " : ">= ") + num(lo);
    if (std::isinf(lo)) return (hi_open ? "< " : "<= ") + num(hi);
    return (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  }
  /// The rule as a predicate: "> 0", "in [0, 1]".
  std::string requirement() const { return (!std::isinf(lo) && !std::isinf(hi) ? "in " : "") + text(); }
};

/// A configuration field that cannot be used: its name, its value and what is accepted.
struct FieldError {
  std::string field;     ///< e.g. "range_m", "start.z_m"
  double value = 0.0;    ///< the offending value
  std::string accepted;  ///< e.g. "> 0"
};

/// The error for `field` when `value` is not finite or lies outside `accepted`, else nullopt
/// (configuration values are finite numbers: unlimited is said otherwise, e.g. `ideal`).
inline std::optional<FieldError> check_field(const char* field, double value, const Interval& accepted) {
  if (!std::isfinite(value)) {
    const std::string finite = "a finite number";
    return FieldError{field, value, accepted.unbounded() ? finite : finite + " " + accepted.requirement()};
  }
  if (accepted.contains(value)) return std::nullopt;
  return FieldError{field, value, accepted.requirement()};
}

/// "section.field = value: must be accepted", for a component's std::invalid_argument.
inline std::string describe(const FieldError& error, const std::string& section) {
  std::ostringstream out;
  out << section << "." << error.field << " = " << error.value << ": must be " << error.accepted;
  return out.str();
}

}  // namespace aquapath::core
