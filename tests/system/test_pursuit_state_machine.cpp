#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "system/pursuit_state_machine.hpp"

namespace quadtrack::system {
namespace {

using target::TrackStatus;

constexpr std::int64_t kSecond = 1'000'000'000;

// A machine that holds after 4 s and searches 4 s later, without a sweep between.
PursuitStateMachine defaultMachine() { return PursuitStateMachine(PursuitOptions{4.0, 4.0, 4.0}); }

// Tracking from t = 1 s, last measurement at 2 s, lost from 2.5 s.
PursuitStateMachine lostAfterTracking() {
  PursuitStateMachine machine = defaultMachine();
  machine.update(TrackStatus::kTentative, 0, 0);
  machine.update(TrackStatus::kTracking, 1 * kSecond, 1 * kSecond);
  machine.update(TrackStatus::kLost, 5 * kSecond / 2, 2 * kSecond);
  return machine;
}

TEST(PursuitStateMachine, SearchesUntilTheFirstConfirmedTrack) {
  PursuitStateMachine machine = defaultMachine();
  EXPECT_EQ(machine.mode(), PursuitMode::kSearch);
  EXPECT_TRUE(machine.update(TrackStatus::kUninitialised, 0, 0).empty());
  EXPECT_TRUE(machine.update(TrackStatus::kTentative, kSecond / 30, kSecond / 30).empty());  // one detection is not a track
  EXPECT_EQ(machine.mode(), PursuitMode::kSearch);
  EXPECT_FALSE(machine.everTracked());
  EXPECT_EQ(machine.update(TrackStatus::kTracking, kSecond / 15, kSecond / 15),
            std::vector<PursuitEvent>{PursuitEvent::kTargetAcquired});
  EXPECT_EQ(machine.mode(), PursuitMode::kTrack);
  EXPECT_TRUE(machine.everTracked());
  EXPECT_TRUE(machine.update(TrackStatus::kTracking, kSecond / 10, kSecond / 10).empty());  // no repeated event
}

TEST(PursuitStateMachine, KeepsFollowingThePredictionWhileLostUpToTheHoldTime) {
  PursuitStateMachine machine = defaultMachine();
  machine.update(TrackStatus::kTracking, 0, 0);
  EXPECT_EQ(machine.update(TrackStatus::kLost, kSecond / 2, 0), std::vector<PursuitEvent>{PursuitEvent::kTargetLost});
  EXPECT_EQ(machine.mode(), PursuitMode::kTrack);
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 4 * kSecond, 0).empty());  // exactly 4 s: not yet
  EXPECT_EQ(machine.mode(), PursuitMode::kTrack);
}

TEST(PursuitStateMachine, HoldsAfterTheHoldTimeCountedFromTheLastMeasurement) {
  PursuitStateMachine machine = lostAfterTracking();
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 6 * kSecond, 2 * kSecond).empty());  // 4 s after the measurement
  EXPECT_EQ(machine.update(TrackStatus::kLost, 6 * kSecond + 1, 2 * kSecond), std::vector<PursuitEvent>{PursuitEvent::kHold});
  EXPECT_EQ(machine.mode(), PursuitMode::kHold);
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 7 * kSecond, 2 * kSecond).empty());  // one event per transition
}

TEST(PursuitStateMachine, SearchesTheNominalRouteAfterAFruitlessHold) {
  PursuitStateMachine machine = lostAfterTracking();
  machine.update(TrackStatus::kLost, 7 * kSecond, 2 * kSecond);
  ASSERT_EQ(machine.mode(), PursuitMode::kHold);
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 10 * kSecond, 2 * kSecond).empty());  // 8 s: not yet
  EXPECT_EQ(machine.update(TrackStatus::kLost, 10 * kSecond + 1, 2 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kSearchAgain});
  EXPECT_EQ(machine.mode(), PursuitMode::kSearch);
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 20 * kSecond, 2 * kSecond).empty());  // search is final while lost
  EXPECT_EQ(machine.mode(), PursuitMode::kSearch);
}

TEST(PursuitStateMachine, SweepsBetweenTheHoldAndTheSearch) {
  // Tracked from 1 s, last measurement at 2 s: hold at 6 s, sweep at 7 s, search at 12 s.
  PursuitStateMachine machine(PursuitOptions{4.0, 10.0, 1.0});
  machine.update(TrackStatus::kTentative, 0, 0);
  machine.update(TrackStatus::kTracking, 1 * kSecond, 1 * kSecond);
  machine.update(TrackStatus::kLost, 5 * kSecond / 2, 2 * kSecond);
  EXPECT_EQ(machine.update(TrackStatus::kLost, 6 * kSecond + 1, 2 * kSecond), std::vector<PursuitEvent>{PursuitEvent::kHold});
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 7 * kSecond, 2 * kSecond).empty());
  EXPECT_EQ(machine.update(TrackStatus::kLost, 7 * kSecond + 1, 2 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kSweep});
  EXPECT_EQ(machine.mode(), PursuitMode::kSweep);
  EXPECT_TRUE(machine.update(TrackStatus::kLost, 16 * kSecond, 2 * kSecond).empty());
  EXPECT_EQ(machine.update(TrackStatus::kLost, 16 * kSecond + 1, 2 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kSearchAgain});
  EXPECT_EQ(machine.mode(), PursuitMode::kSearch);
  // Found during a sweep.
  PursuitStateMachine sweeping(PursuitOptions{4.0, 10.0, 1.0});
  sweeping.update(TrackStatus::kTracking, 1 * kSecond, 1 * kSecond);
  sweeping.update(TrackStatus::kLost, 5 * kSecond / 2, 2 * kSecond);
  sweeping.update(TrackStatus::kLost, 6 * kSecond + 1, 2 * kSecond);
  sweeping.update(TrackStatus::kLost, 8 * kSecond, 2 * kSecond);
  ASSERT_EQ(sweeping.mode(), PursuitMode::kSweep);
  EXPECT_EQ(sweeping.update(TrackStatus::kTracking, 9 * kSecond, 9 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kTargetRegained});
  EXPECT_EQ(sweeping.mode(), PursuitMode::kTrack);
}

TEST(PursuitStateMachine, RegainsFromEveryMode) {
  // From track (lost, then found within the hold time).
  PursuitStateMachine tracking = lostAfterTracking();
  EXPECT_EQ(tracking.update(TrackStatus::kTracking, 3 * kSecond, 3 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kTargetRegained});
  EXPECT_EQ(tracking.mode(), PursuitMode::kTrack);
  // From hold.
  PursuitStateMachine holding = lostAfterTracking();
  holding.update(TrackStatus::kLost, 7 * kSecond, 2 * kSecond);
  ASSERT_EQ(holding.mode(), PursuitMode::kHold);
  EXPECT_EQ(holding.update(TrackStatus::kTracking, 8 * kSecond, 8 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kTargetRegained});
  EXPECT_EQ(holding.mode(), PursuitMode::kTrack);
  // From the search after a hold, through a fresh track (the loop resets the EKF when a
  // detection far from the drifted prediction is rejected).
  PursuitStateMachine searching = lostAfterTracking();
  searching.update(TrackStatus::kLost, 7 * kSecond, 2 * kSecond);
  searching.update(TrackStatus::kLost, 11 * kSecond, 2 * kSecond);
  ASSERT_EQ(searching.mode(), PursuitMode::kSearch);
  EXPECT_TRUE(searching.update(TrackStatus::kUninitialised, 12 * kSecond, 2 * kSecond).empty());
  EXPECT_TRUE(searching.update(TrackStatus::kTentative, 12 * kSecond, 12 * kSecond).empty());
  EXPECT_EQ(searching.update(TrackStatus::kTracking, 13 * kSecond, 13 * kSecond),
            std::vector<PursuitEvent>{PursuitEvent::kTargetRegained});
  EXPECT_EQ(searching.mode(), PursuitMode::kTrack);
}

TEST(PursuitStateMachine, EventsHaveTheNamesOfEventsCsv) {
  EXPECT_EQ(toString(PursuitEvent::kTargetAcquired), "target_acquired");
  EXPECT_EQ(toString(PursuitEvent::kTargetRegained), "target_regained");
  EXPECT_EQ(toString(PursuitEvent::kTargetLost), "target_lost");
  EXPECT_EQ(toString(PursuitEvent::kHold), "hold");
  EXPECT_EQ(toString(PursuitEvent::kSweep), "sweep");
  EXPECT_EQ(toString(PursuitEvent::kSearchAgain), "search");
}

TEST(PursuitOptions, RejectsTimesThatAreNotPositive) {
  std::string error;
  EXPECT_TRUE((PursuitOptions{4.0, 4.0}.isValid(&error))) << error;
  EXPECT_FALSE((PursuitOptions{0.0, 4.0}.isValid(&error)));
  EXPECT_NE(error.find("hold_after_s"), std::string::npos) << error;
  EXPECT_FALSE((PursuitOptions{4.0, -1.0}.isValid(&error)));
  EXPECT_NE(error.find("search_after_hold_s"), std::string::npos) << error;
  EXPECT_TRUE((PursuitOptions{4.0, 4.0, 0.0}.isValid(&error))) << error;  // sweep at once
  EXPECT_FALSE((PursuitOptions{4.0, 4.0, -0.5}.isValid(&error)));
  EXPECT_NE(error.find("sweep_after_hold_s"), std::string::npos) << error;
}

}  // namespace
}  // namespace quadtrack::system
