#include "system/pursuit_state_machine.hpp"

#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::system {

std::string toString(PursuitEvent event) {
  switch (event) {
    case PursuitEvent::kTargetAcquired: return "target_acquired";
    case PursuitEvent::kTargetRegained: return "target_regained";
    case PursuitEvent::kTargetLost: return "target_lost";
    case PursuitEvent::kHold: return "hold";
    case PursuitEvent::kSweep: return "sweep";
    case PursuitEvent::kSearchAgain: return "search";
  }
  return "unknown";
}

bool PursuitOptions::isValid(std::string* error) const {
  if (!(hold_after_s > 0.0) || !std::isfinite(hold_after_s)) {
    return common::reportInvalid(error, "hold_after_s must be > 0 and finite");
  }
  if (!(search_after_hold_s > 0.0) || !std::isfinite(search_after_hold_s)) {
    return common::reportInvalid(error, "search_after_hold_s must be > 0 and finite");
  }
  if (!(sweep_after_hold_s >= 0.0) || !std::isfinite(sweep_after_hold_s)) {
    return common::reportInvalid(error, "sweep_after_hold_s must be >= 0 and finite");
  }
  return true;
}

PursuitStateMachine::PursuitStateMachine(const PursuitOptions& options) : options_(options) {}

std::vector<PursuitEvent> PursuitStateMachine::update(target::TrackStatus status, std::int64_t t_ns,
                                                      std::int64_t last_accepted_ns) {
  if (status != last_status_) {
    last_status_ = status;
    if (status == target::TrackStatus::kTracking) {
      const PursuitEvent event = ever_tracked_ ? PursuitEvent::kTargetRegained : PursuitEvent::kTargetAcquired;
      ever_tracked_ = true;
      mode_ = PursuitMode::kTrack;
      return {event};
    }
    if (status == target::TrackStatus::kLost) return {PursuitEvent::kTargetLost};
    return {};
  }
  if (status != target::TrackStatus::kLost) return {};
  // The lost timers count from the last accepted measurement, not from the loss.
  const double lost_s = static_cast<double>(t_ns - last_accepted_ns) * 1e-9;
  if (mode_ == PursuitMode::kTrack && lost_s > options_.hold_after_s) {
    mode_ = PursuitMode::kHold;
    return {PursuitEvent::kHold};
  }
  const bool sweeps = options_.sweep_after_hold_s < options_.search_after_hold_s;
  if (mode_ == PursuitMode::kHold && sweeps && lost_s > options_.hold_after_s + options_.sweep_after_hold_s) {
    mode_ = PursuitMode::kSweep;
    return {PursuitEvent::kSweep};
  }
  const bool searching = mode_ == PursuitMode::kHold || mode_ == PursuitMode::kSweep;
  if (searching && lost_s > options_.hold_after_s + options_.search_after_hold_s) {
    mode_ = PursuitMode::kSearch;
    return {PursuitEvent::kSearchAgain};
  }
  return {};
}

}  // namespace quadtrack::system
