#include "plot/axis_ticks.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace quadtrack::plot {
namespace {

// Slack for "is this value a multiple of the step": index arithmetic is off by a few ulps.
constexpr double kIndexTolerance = 1e-9;
// Tick indices beyond this would lose integer precision in a double.
constexpr double kMaxIndex = 4503599627370496.0;  // 2^52

// 10^n; exact for |n| <= 22, where every power of ten is a double.
double powerOfTen(int n) {
  if (n < 0) return 1.0 / powerOfTen(-n);
  if (n > 22) return std::pow(10.0, n);
  double value = 1.0;
  for (int i = 0; i < n; ++i) value *= 10.0;
  return value;
}

// value / step, as a real number (ticks sit at its integers).
double stepIndex(double value, const TickStep& step) {
  const double scaled = step.exponent >= 0 ? value / powerOfTen(step.exponent) : value * powerOfTen(-step.exponent);
  return scaled / step.mantissa;
}

}  // namespace

double TickStep::value() const { return multiple(1); }

double TickStep::multiple(long long k) const {
  const double units = static_cast<double>(k * mantissa);
  return exponent >= 0 ? units * powerOfTen(exponent) : units / powerOfTen(-exponent);
}

TickStep niceStep(double span, int target_intervals) {
  const double raw = span / std::clamp(target_intervals, 1, 50);
  if (!(raw > 0.0) || !std::isfinite(raw)) return {};
  int exponent = static_cast<int>(std::floor(std::log10(raw)));
  const double fraction = raw / powerOfTen(exponent);
  // The slack keeps a raw step of exactly 2 (give or take rounding) at 2 rather than 5.
  for (const int mantissa : {1, 2, 5}) {
    if (fraction <= mantissa * (1.0 + kIndexTolerance)) return {mantissa, exponent};
  }
  return {1, exponent + 1};
}

std::optional<std::pair<double, double>> finiteRange(std::span<const double> values) {
  std::optional<std::pair<double, double>> range;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    if (!range) {
      range.emplace(v, v);
    } else {
      range->first = std::min(range->first, v);
      range->second = std::max(range->second, v);
    }
  }
  return range;
}

std::pair<double, double> paddedRange(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  // Clamped so that the width hi - lo stays finite.
  constexpr double kLargest = 1e300;
  lo = std::clamp(lo, -kLargest, kLargest);
  hi = std::clamp(hi, -kLargest, kLargest);
  if (lo > hi) std::swap(lo, hi);
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo > 1e-9 * magnitude) return {lo, hi};
  const double center = 0.5 * lo + 0.5 * hi;
  const double pad = center == 0.0 ? 1.0 : 0.1 * std::abs(center);
  return {center - pad, center + pad};
}

AxisTicks ticksWithin(double lo, double hi, const TickStep& step) {
  AxisTicks ticks{.lo = lo, .hi = hi, .step = step, .values = {}, .decimals = std::max(0, -step.exponent)};
  const double first = std::ceil(stepIndex(lo, step) - kIndexTolerance);
  const double last = std::floor(stepIndex(hi, step) + kIndexTolerance);
  if (!(std::abs(first) <= kMaxIndex && std::abs(last) <= kMaxIndex)) return ticks;
  for (auto k = static_cast<long long>(first); k <= static_cast<long long>(last); ++k) ticks.values.push_back(step.multiple(k));
  return ticks;
}

AxisTicks niceTicks(double data_min, double data_max, int target_intervals) {
  const auto [lo, hi] = paddedRange(data_min, data_max);
  const TickStep step = niceStep(hi - lo, target_intervals);
  const double first = std::floor(stepIndex(lo, step) + kIndexTolerance);
  const double last = std::ceil(stepIndex(hi, step) - kIndexTolerance);
  return ticksWithin(step.multiple(static_cast<long long>(first)), step.multiple(static_cast<long long>(last)), step);
}

std::string tickLabel(double value, int decimals) {
  std::string text = fmt::format("{:.{}f}", value, std::max(decimals, 0));
  if (text.front() == '-' && text.find_first_not_of("0.", 1) == std::string::npos) text.erase(0, 1);
  return text;
}

}  // namespace quadtrack::plot
