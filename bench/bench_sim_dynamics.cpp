// The simulator's per-step kernels: one quadrotor RK4 step (1 ms), one inner-loop update,
// one IMU sample, and 10 s of closed-loop flight (dynamics and inner loop at 1 kHz, IMU at
// 200 Hz) reported as simulated seconds per wall second. Baseline measured in the same run:
// one evaluation of the dynamics' derivatives (an RK4 step costs four of them).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "common/rotation.hpp"
#include "sim/attitude_controller.hpp"
#include "sim/imu_model.hpp"
#include "sim/quadrotor.hpp"

namespace {

using namespace quadtrack;

constexpr double kControlPeriod_s = 1e-3;
constexpr int kImuDecimation = 5;  // 1 kHz / 200 Hz

// A generic state: moving, tilted, rotating, rotors away from their commands.
sim::QuadrotorState benchState(const sim::QuadrotorParameters& p) {
  sim::QuadrotorState s = sim::hoverState(p, Eigen::Vector3d(0.5, -1.0, 1.2), 0.3);
  s.v_world = Eigen::Vector3d(0.8, -0.3, 0.2);
  s.q_world_body = common::expQuaternion(Eigen::Vector3d(0.2, -0.15, 0.3));
  s.omega_body = Eigen::Vector3d(0.7, -1.1, 0.4);
  s.rotor_speeds = Eigen::Vector4d(650.0, 720.0, 700.0, 760.0);
  return s;
}

const Eigen::Vector4d kCommands(800.0, 600.0, 700.0, 650.0);

void BM_QuadrotorDerivatives(benchmark::State& state) {
  const sim::QuadrotorDynamics dynamics;
  const sim::QuadrotorState s = benchState(dynamics.parameters());
  for (auto _ : state) benchmark::DoNotOptimize(dynamics.derivatives(s, kCommands));
}
BENCHMARK(BM_QuadrotorDerivatives);

void BM_QuadrotorRk4Step1ms(benchmark::State& state) {
  const sim::QuadrotorDynamics dynamics;
  const sim::QuadrotorState s = benchState(dynamics.parameters());
  for (auto _ : state) benchmark::DoNotOptimize(dynamics.step(s, kCommands, kControlPeriod_s));
}
BENCHMARK(BM_QuadrotorRk4Step1ms);

void BM_InnerLoopUpdate(benchmark::State& state) {
  const sim::QuadrotorParameters p;
  sim::AttitudeController controller(p);
  const sim::QuadrotorState s = benchState(p);
  sim::AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = p.mass_kg * p.gravity_m_s2;
  setpoint.q_world_body_desired = common::yawQuaternion(0.5);
  for (auto _ : state) benchmark::DoNotOptimize(controller.updateAttitude(s, setpoint, kControlPeriod_s));
}
BENCHMARK(BM_InnerLoopUpdate);

void BM_ImuSample(benchmark::State& state) {
  const sim::QuadrotorDynamics dynamics;
  const sim::QuadrotorState s = benchState(dynamics.parameters());
  const sim::BodyKinematics truth = sim::bodyKinematics(s, dynamics.derivatives(s, kCommands));
  sim::ImuSimulator imu(sim::ImuParameters{}, 7);
  std::int64_t t_ns = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(imu.sample(t_ns, truth));
    t_ns += 5'000'000;
  }
}
BENCHMARK(BM_ImuSample);

// 10 s of hover-and-tilt flight: the inner loop tracks a slowly rocking attitude.
void BM_TenSecondsDynamicsAndImu(benchmark::State& state) {
  constexpr double kDuration_s = 10.0;
  const sim::QuadrotorDynamics dynamics;
  const sim::QuadrotorParameters& p = dynamics.parameters();
  const int steps = static_cast<int>(std::lround(kDuration_s / kControlPeriod_s));
  for (auto _ : state) {
    sim::AttitudeController controller(p);
    sim::ImuSimulator imu(sim::ImuParameters{}, 7);
    sim::QuadrotorState s = sim::hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
    sim::AttitudeSetpoint setpoint;
    setpoint.collective_thrust_n = p.mass_kg * p.gravity_m_s2;
    for (int k = 0; k < steps; ++k) {
      const double t = k * kControlPeriod_s;
      setpoint.q_world_body_desired =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * std::sin(2.0 * t), Eigen::Vector3d::UnitX()));
      const sim::InnerLoopOutput out = controller.updateAttitude(s, setpoint, kControlPeriod_s);
      if (k % kImuDecimation == 0) {
        const sim::QuadrotorDerivatives d = dynamics.derivatives(s, out.mixer.rotor_speed_commands);
        benchmark::DoNotOptimize(imu.sample(static_cast<std::int64_t>(k) * 1'000'000, sim::bodyKinematics(s, d)));
      }
      s = dynamics.step(s, out.mixer.rotor_speed_commands, kControlPeriod_s);
    }
    benchmark::DoNotOptimize(s);
  }
  // Simulated seconds per wall-clock second.
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(kDuration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TenSecondsDynamicsAndImu)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
