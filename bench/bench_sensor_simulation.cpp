// How much faster than real time the whole sensor simulation runs on a scenario: the
// excitation flight's state, the 200 Hz IMU, and the three 30 Hz cameras (stereo pair and
// the tag camera) rendered with two threads; no file output.

#include <benchmark/benchmark.h>

#include <chrono>

#include "system/sim_setup.hpp"
#include "sim/excitation_trajectory.hpp"
#include "sim/quadrotor.hpp"

namespace {

using namespace quadtrack;

void BM_SensorSimulation(benchmark::State& state) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const system::SensorRig rig = system::defaultSensorRig();
  sim::ExcitationOptions excitation;
  excitation.bounds_world = system::freeBoxAroundStart(s, 4.0);
  excitation.margin_m = 0.05;
  std::string error;
  const std::optional<sim::ExcitationTrajectory> trajectory = sim::ExcitationTrajectory::create(excitation, &error);
  if (!trajectory) {
    state.SkipWithError(error.c_str());
    return;
  }
  sim::RenderOptions options;
  options.threads = static_cast<int>(state.range(0));
  const sim::RenderWorld world = system::renderWorldFor(s);
  std::vector<sim::Renderer> renderers;
  std::vector<Eigen::Isometry3d> mounts;
  for (const system::RigCamera& camera : rig.stereo) renderers.emplace_back(world, camera.spec, options), mounts.push_back(camera.T_body_cam);
  renderers.emplace_back(world, rig.tag_camera.spec, options);
  mounts.push_back(rig.tag_camera.T_body_cam);
  const sim::UgvPath ugv = system::ugvPathFor(s);
  const sim::QuadrotorParameters quadrotor;
  constexpr double kSimulated_s = 2.0;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    sim::ImuSimulator imu(rig.imu, 1);
    std::uint64_t frame = 0;
    for (int k = 0; k <= static_cast<int>(kSimulated_s * rig.imu.rate_hz); ++k) {
      const double t_s = k / rig.imu.rate_hz;
      const sim::FlatAttitude attitude =
          sim::flatnessToAttitude(trajectory->evaluate(t_s), quadrotor.mass_kg, quadrotor.gravity_m_s2);
      benchmark::DoNotOptimize(imu.sample(static_cast<std::int64_t>(k) * 5'000'000, attitude.kinematics));
      if (t_s * 30.0 < static_cast<double>(frame)) continue;
      Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
      T_world_body.linear() = attitude.kinematics.q_world_body.toRotationMatrix();
      T_world_body.translation() = trajectory->evaluate(t_s).p_world;
      const sim::UgvState u = ugv.sample(t_s);
      Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
      T_world_ugv.linear() = Eigen::AngleAxisd(u.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T_world_ugv.translation() << u.p_world_xy, 0.0;
      for (std::size_t c = 0; c < renderers.size(); ++c) {
        benchmark::DoNotOptimize(renderers[c].render(T_world_ugv, T_world_body * mounts[c], frame));
      }
      ++frame;
    }
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  state.counters["real_time_factor"] = kSimulated_s / wall_s;
}

BENCHMARK(BM_SensorSimulation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
