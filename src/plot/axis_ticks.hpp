#pragma once
// Axis ranges and "nice" tick values (1, 2 or 5 × 10^k), so that tick labels are short
// round numbers a reader can interpolate between.

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace quadtrack::plot {

/// A tick spacing mantissa × 10^exponent, with mantissa 1, 2 or 5. Kept in this form so
/// that tick k is computed as the decimal k·mantissa·10^exponent rounded once (0.3, not
/// 3 × 0.1 = 0.30000000000000004).
struct TickStep {
  int mantissa = 1;
  int exponent = 0;

  /// The spacing as a number.
  double value() const;
  /// The k-th multiple of the spacing, correctly rounded for exponent >= -22.
  double multiple(long long k) const;
};

/// The smallest nice step at least span / target_intervals (span > 0, target clamped to
/// [1, 50]): a range of span then needs at most target_intervals + 2 steps.
TickStep niceStep(double span, int target_intervals);

/// An axis: its range and the tick values to mark and label.
struct AxisTicks {
  double lo = 0.0;             ///< start of the axis range, data units
  double hi = 1.0;             ///< end of the axis range, > lo
  TickStep step;               ///< spacing of the ticks
  std::vector<double> values;  ///< the multiples of step within [lo, hi], ascending
  int decimals = 0;            ///< digits after the decimal point that print every tick exactly
};

/// The smallest and largest finite value (NaN and ±inf ignored); nullopt when there is none.
std::optional<std::pair<double, double>> finiteRange(std::span<const double> values);

/// [lo, hi] when it is wide enough to draw; a degenerate range (all values equal, or a
/// width below 1e-9 of their magnitude, where ticks would be rounding noise) is widened
/// about its centre by 10 % of its magnitude, or by 1 around 0. Non-finite input gives [0, 1].
std::pair<double, double> paddedRange(double lo, double hi);

/// The ticks of the multiples of step within [lo, hi]; the range is kept as given (a
/// fixed axis range, a time axis that should end where the data ends). Needs lo <= hi.
AxisTicks ticksWithin(double lo, double hi, const TickStep& step);

/// Nice ticks for data in [data_min, data_max] with about target_intervals intervals; the
/// range is first padded (paddedRange), then widened to the outermost ticks, so that the
/// data fits and both ends of the axis are labelled.
AxisTicks niceTicks(double data_min, double data_max, int target_intervals = 5);

/// value with decimals digits after the point, never "-0" ("-0.00" prints "0.00").
std::string tickLabel(double value, int decimals);

}  // namespace quadtrack::plot
