#include <gtest/gtest.h>

#include <vector>

#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/simulated_vehicle.hpp"

namespace quadtrack::system {
namespace {

// Records the ticks it is asked for, on a 200 Hz schedule.
class TickRecorder final : public ImuTicks {
 public:
  std::int64_t nextTickNs() const override { return next_ns_; }
  void tick(std::int64_t t_ns, const sim::QuadrotorState&, const sim::BodyKinematics& kinematics) override {
    times_ns.push_back(t_ns);
    specific_force_z.push_back(kinematics.specific_force_body.z());
    next_ns_ += 5'000'000;
  }
  std::vector<std::int64_t> times_ns;
  std::vector<double> specific_force_z;

 private:
  std::int64_t next_ns_ = 5'000'000;
};

TEST(SimulatedVehicle, FliesToAReferenceAndServesEveryImuTickOnTheWay) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  const TrackingLoopOptions options = loopOptionsFor(s);
  SimulatedVehicle vehicle(s, options);
  EXPECT_EQ(vehicle.state().p_world, s.uav.start_position);
  control::FlatReference reference;
  reference.p_world = s.uav.start_position + Eigen::Vector3d(1.0, 0.0, 0.0);
  reference.yaw_rad = s.uav.start_yaw;
  TickRecorder imu;
  const std::int64_t period_ns = 10'000'000;  // 100 Hz
  for (std::int64_t t = 0; t < 5'000'000'000; t += period_ns) vehicle.fly(t, period_ns, vehicle.truth(), reference, &imu);
  EXPECT_LT((vehicle.state().p_world - reference.p_world).norm(), 0.02);
  EXPECT_LT(vehicle.state().v_world.norm(), 0.05);
  EXPECT_FALSE(vehicle.diverged());
  // Every 5 ms tick of (0, 5 s] was served, in order, as it came due.
  ASSERT_EQ(imu.times_ns.size(), 1000u);
  for (std::size_t k = 0; k < imu.times_ns.size(); ++k) EXPECT_EQ(imu.times_ns[k], static_cast<std::int64_t>(k + 1) * 5'000'000);
  // Hovering at the end: the accelerometer reads about g up.
  EXPECT_NEAR(imu.specific_force_z.back(), 9.81, 0.05);
  EXPECT_NEAR(vehicle.accelerationWorld().norm(), 0.0, 0.05);
  // Resting on the floor with the motors off: the floor carries the weight.
  vehicle.rest();
  EXPECT_NEAR(vehicle.kinematics().specific_force_body.z(), 9.81, 0.01);
  EXPECT_EQ(vehicle.accelerationWorld(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace quadtrack::system
