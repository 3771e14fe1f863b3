#pragma once
// What the UAV pursues, as a state machine over the target track's life cycle (the EKF's
// TrackStatus) and the time since the last accepted measurement:
//
//   search ──(track confirmed)──> track ──(lost for hold_after_s)──> hold ──(sweep_after_hold_s)──> sweep
//     ^                             ^                                  │                             │
//     │                             └──────(track confirmed)───────────┴─────────────────────────────┤
//     └──────────────────────(lost for hold_after_s + search_after_hold_s)───────────────────────────┘
//
// search: follow the target's nominal route (before the first detection, and after a hold
// and sweep that found nothing); track: follow the EKF's prediction, also while the track is
// lost, up to hold_after_s; hold: stay at the last prediction and turn to look for the
// target; sweep: fly a spiral around where it is expected (search_sweep.hpp). A sweep_after_hold_s that is not
// below search_after_hold_s leaves the sweep out.

#include <cstdint>
#include <string>
#include <vector>

#include "target/target_ekf.hpp"

namespace quadtrack::system {

/// What the planner is asked to follow.
enum class PursuitMode {
  kSearch,  ///< the target's nominal route
  kTrack,   ///< the EKF's prediction
  kHold,    ///< the last prediction, turning on the spot
  kSweep,   ///< a spiral around where the decaying prediction has the target
};

/// A transition of the pursuit or of the track it follows.
enum class PursuitEvent {
  kTargetAcquired,  ///< the first confirmed track: search → track
  kTargetRegained,  ///< a later confirmed track: track, hold, sweep or search → track
  kTargetLost,      ///< the track lost its measurements (the mode stays track)
  kHold,            ///< lost for hold_after_s: track → hold
  kSweep,           ///< held for sweep_after_hold_s: hold → sweep
  kSearchAgain,     ///< held (and swept) for search_after_hold_s: hold or sweep → search
};

/// The event's name in events.csv ("target_acquired", "hold", "sweep", "search", ...).
std::string toString(PursuitEvent event);

/// The times of the machine, s.
struct PursuitOptions {
  double hold_after_s = 4.0;         ///< lost this long: hold
  double search_after_hold_s = 4.0;  ///< held (and swept) this long without finding the target: search
  double sweep_after_hold_s = 1.0;   ///< held this long: sweep (none when >= search_after_hold_s)

  /// False, with a message naming the option, when a time is not positive (the sweep's:
  /// negative) or not finite.
  bool isValid(std::string* error) const;
};

/// The pursuit's state; starts in search. Options must be valid (checked by the caller).
class PursuitStateMachine {
 public:
  explicit PursuitStateMachine(const PursuitOptions& options);

  /// Takes the track's status at t_ns, with the time of its last accepted measurement;
  /// returns the transitions taken, in order (usually none).
  std::vector<PursuitEvent> update(target::TrackStatus status, std::int64_t t_ns, std::int64_t last_accepted_ns);

  /// The current mode.
  PursuitMode mode() const { return mode_; }
  /// Whether a track was ever confirmed.
  bool everTracked() const { return ever_tracked_; }

 private:
  PursuitOptions options_;
  PursuitMode mode_ = PursuitMode::kSearch;
  target::TrackStatus last_status_ = target::TrackStatus::kUninitialised;
  bool ever_tracked_ = false;
};

}  // namespace quadtrack::system
