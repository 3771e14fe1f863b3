#include "mavlink/link_impairment.hpp"

#include <algorithm>
#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::mavlink {

bool LinkImpairmentOptions::isValid(std::string* error) const {
  if (!(loss_probability >= 0.0 && loss_probability < 1.0)) return common::reportInvalid(error, "--link-loss must lie in [0, 1)");
  if (!(delay_ms >= 0.0 && std::isfinite(delay_ms))) return common::reportInvalid(error, "--link-delay must be a finite number of ms >= 0");
  return true;
}

LinkImpairment::LinkImpairment(LinkImpairmentOptions options) : options_(options), rng_(options.seed) {}

void LinkImpairment::push(std::vector<std::uint8_t> datagram, double now_s) {
  ++stats_.offered;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (options_.loss_probability > 0.0 && uniform(rng_) < options_.loss_probability) {
    ++stats_.dropped;
    return;
  }
  double delay_s = options_.delay_ms * 1e-3;
  if (options_.reorder) delay_s += uniform(rng_) * std::max(delay_s, 5e-3);
  in_flight_.emplace(std::make_pair(now_s + delay_s, stats_.offered), std::move(datagram));
}

std::vector<std::vector<std::uint8_t>> LinkImpairment::due(double now_s) {
  std::vector<std::vector<std::uint8_t>> arrived;
  while (!in_flight_.empty() && in_flight_.begin()->first.first <= now_s) {
    arrived.push_back(std::move(in_flight_.begin()->second));
    in_flight_.erase(in_flight_.begin());
    ++stats_.delivered;
  }
  return arrived;
}

}  // namespace quadtrack::mavlink
