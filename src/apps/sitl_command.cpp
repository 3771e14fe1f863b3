#include "apps/sitl_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <unistd.h>

#include "apps/run_command.hpp"
#include "apps/stop_on_signal.hpp"
#include "common/input_error.hpp"
#include "common/rotation.hpp"
#include "mavlink/connection.hpp"
#include "mavlink/ned_enu.hpp"
#include "mavlink/offboard_state_machine.hpp"
#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/simulated_vehicle.hpp"

namespace quadtrack::apps {
namespace {

namespace mav = quadtrack::mavlink;

// The vehicle counts as landed this close to the floor and this slow.
constexpr double kLandedHeight_m = 0.05;
constexpr double kLandedSpeed_m_s = 0.3;

// The vehicle, its commander and its link, stepped once per control period.
class SitlVehicle {
 public:
  SitlVehicle(const scenario::Scenario& scenario, const system::TrackingLoopOptions& loop_options,
              std::unique_ptr<mav::Connection> link, const std::string& events_path)
      : floor_z_(scenario.world.bounds.min.z()),
        vehicle_(scenario, loop_options),
        control_ns_(std::llround(1e9 / loop_options.control_rate_hz)),
        link_(std::move(link)),
        events_(events_path) {
    if (!events_) throw common::InputError(events_path + ": cannot create the event log");
    events_ << "time_s,event\n";
    commander_.startAirborne(commanderState());
    mode_ = commander_.customMode();
  }

  // What arrived by now_s (wall clock), waiting up to wait_s for it.
  void receive(double now_s, double wait_s) {
    for (const mav::Frame& frame : link_->poll(now_s, wait_s)) handle(frame, time_s(), now_s);
  }

  // One control period: the commander's transitions, the flight, the telemetry.
  void advance(double now_s) {
    const double t = time_s();
    for (const std::string& event : commander_.update(t, commanderState())) note(t, now_s, event);
    if (commander_.customMode() != mode_) {
      mode_ = commander_.customMode();
      note(t, now_s, "mode " + mav::px4ModeName(mode_));
    }
    fly();
    time_ns_ += control_ns_;
    sendTelemetry(now_s);
  }

  bool diverged() const { return vehicle_.diverged(); }
  double time_s() const { return static_cast<double>(time_ns_) * 1e-9; }
  double controlPeriod_s() const { return static_cast<double>(control_ns_) * 1e-9; }
  mav::ConnectionStats stats() const { return link_->stats(); }

 private:
  mav::VehicleState commanderState() const {
    const sim::QuadrotorState& s = vehicle_.state();
    return {mav::nedFromEnu(s.p_world), mav::yawNedFromEnu(common::yawOf(s.q_world_body)), landed()};
  }

  bool landed() const {
    const sim::QuadrotorState& s = vehicle_.state();
    return s.p_world.z() - floor_z_ <= kLandedHeight_m && s.v_world.norm() <= kLandedSpeed_m_s;
  }

  void note(double t, double now_s, const std::string& event) {
    events_ << fmt::format("{:.3f},\"{}\"\n", t, event) << std::flush;
    fmt::print("sitl: {:8.3f} s  {}\n", t, event);
    mav::StatusText text;
    text.severity = 6;  // MAV_SEVERITY_INFO
    // Not NUL-terminated when it fills the field, as the message allows.
    std::memcpy(text.text.data(), event.data(), std::min(event.size(), text.text.size()));
    link_->send(text, now_s);
  }

  void handle(const mav::Frame& frame, double t, double now_s) {
    const mav::MessageCatalog& catalog = link_->catalog();
    if (const auto command = mav::decodeMessage<mav::CommandLong>(frame, catalog)) {
      std::optional<mav::CommandAck> ack = commander_.handleCommand(*command, t, commanderState());
      if (!ack) return;
      ack->target_system = frame.header.system_id;
      ack->target_component = frame.header.component_id;
      link_->send(*ack, now_s);
      note(t, now_s, fmt::format("command {} from {}/{}: result {}", command->command, frame.header.system_id,
                                 frame.header.component_id, ack->result));
    } else if (const auto odometry = mav::decodeMessage<mav::Odometry>(frame, catalog)) {
      fuseExternalVision(*odometry);
    } else if (const auto setpoint = mav::decodeMessage<mav::SetPositionTargetLocalNed>(frame, catalog)) {
      commander_.handleSetpoint(*setpoint, t);
    } else if (const auto sync = mav::decodeMessage<mav::Timesync>(frame, catalog)) {
      if (sync->tc1 != 0) return;  // an answer, not a request
      mav::Timesync reply;
      reply.tc1 = static_cast<std::int64_t>(std::llround(t * 1e9)) + 1;  // never 0: that marks a request
      reply.ts1 = sync->ts1;
      reply.target_system = frame.header.system_id;
      reply.target_component = frame.header.component_id;
      link_->send(reply, now_s);
    }
  }

  // EKF2 with external vision, as PX4 is set up for a VIO companion (EKF2_EV_CTRL): its
  // position and velocity follow the companion's ODOMETRY. Modelled as the truth plus the
  // vision's error at its last message, held until the next; attitude and rates stay the
  // truth (EKF2 has its own IMU). Without ODOMETRY (a companion on ground truth) the
  // estimate is the truth.
  void fuseExternalVision(const mav::Odometry& odometry) {
    if (odometry.frame_id != mav::kFrameLocalNed || !std::isfinite(odometry.x)) return;
    const sim::QuadrotorState& s = vehicle_.state();
    vision_position_error_ = mav::enuFromNed(Eigen::Vector3d(odometry.x, odometry.y, odometry.z)) - s.p_world;
    if (odometry.child_frame_id == mav::kFrameBodyFrd && std::isfinite(odometry.vx)) {
      const Eigen::Vector3d v_flu = mav::fluFromFrd(Eigen::Vector3d(odometry.vx, odometry.vy, odometry.vz));
      vision_velocity_error_ = s.q_world_body * v_flu - s.v_world;
    }
  }

  control::VehicleState estimate() const {
    control::VehicleState estimate = vehicle_.truth();
    estimate.p_world += vision_position_error_;
    estimate.v_world += vision_velocity_error_;
    return estimate;
  }

  // The commander's target as the vehicle's flat reference (ENU) for this period.
  void fly() {
    const mav::VehicleTarget target = commander_.target();
    const sim::QuadrotorState& s = vehicle_.state();
    if (target.kind == mav::VehicleTarget::Kind::kIdle) {
      vehicle_.rest();  // disarmed: on the ground, or (forced in the air) frozen where it was
      return;
    }
    control::FlatReference reference;
    reference.p_world = mav::enuFromNed(target.p_ned);
    reference.v_world = mav::enuFromNed(target.v_ned);
    reference.a_world = mav::enuFromNed(target.a_ned);
    reference.yaw_rad = mav::yawEnuFromNed(target.yaw_ned);
    reference.yaw_rate_rad_s = mav::yawRateEnuFromNed(target.yaw_rate_ned);
    if (target.kind == mav::VehicleTarget::Kind::kLand) {
      // Down at the landing speed from where the descent began, to the floor.
      const double speed = -reference.v_world.z();
      land_z_ = std::max(floor_z_, land_z_.value_or(s.p_world.z()) - speed * controlPeriod_s());
      reference.p_world.z() = *land_z_;
      if (*land_z_ <= floor_z_) reference.v_world.z() = 0.0;
    } else {
      land_z_.reset();
    }
    if (!target.use_position) reference.p_world = s.p_world + reference.v_world * controlPeriod_s();
    vehicle_.fly(time_ns_, control_ns_, estimate(), reference, nullptr);
  }

  // True when a tick of every_ns falls in the period just flown, (time − period, time]
  // (the first period counts as one): 50 Hz and 1 Hz streams at any control rate.
  bool tickInLastPeriod(std::int64_t every_ns) const {
    return time_ns_ == control_ns_ || (time_ns_ - control_ns_) / every_ns != time_ns_ / every_ns;
  }

  void sendTelemetry(double now_s) {
    const double t = time_s();
    const auto time_boot_ms = static_cast<std::uint32_t>(std::llround(t * 1e3));
    const auto time_usec = static_cast<std::uint64_t>(std::llround(t * 1e6));
    const sim::QuadrotorState& s = vehicle_.state();
    const Eigen::Vector3d p_ned = mav::nedFromEnu(s.p_world);
    const Eigen::Vector3d v_ned = mav::nedFromEnu(s.v_world);
    const Eigen::Quaterniond q_ned_frd = mav::nedFrdFromEnuFlu(s.q_world_body);
    const Eigen::Vector3d omega_frd = mav::frdFromFlu(s.omega_body);
    const Eigen::Vector3d specific_force_frd = mav::frdFromFlu(vehicle_.kinematics().specific_force_body);

    mav::LocalPositionNed position;
    position.time_boot_ms = time_boot_ms;
    position.x = static_cast<float>(p_ned.x()), position.y = static_cast<float>(p_ned.y()), position.z = static_cast<float>(p_ned.z());
    position.vx = static_cast<float>(v_ned.x()), position.vy = static_cast<float>(v_ned.y()), position.vz = static_cast<float>(v_ned.z());
    link_->send(position, now_s);
    mav::HilStateQuaternion truth;
    truth.time_usec = time_usec;
    truth.attitude_quaternion = {static_cast<float>(q_ned_frd.w()), static_cast<float>(q_ned_frd.x()),
                                 static_cast<float>(q_ned_frd.y()), static_cast<float>(q_ned_frd.z())};
    truth.rollspeed = static_cast<float>(omega_frd.x());
    truth.pitchspeed = static_cast<float>(omega_frd.y());
    truth.yawspeed = static_cast<float>(omega_frd.z());
    const mav::GeodeticPosition geodetic = origin_.fromNed(p_ned);
    truth.lat = geodetic.lat_e7, truth.lon = geodetic.lon_e7, truth.alt = geodetic.alt_mm;
    truth.vx = static_cast<std::int16_t>(std::llround(v_ned.x() * 100.0));
    truth.vy = static_cast<std::int16_t>(std::llround(v_ned.y() * 100.0));
    truth.vz = static_cast<std::int16_t>(std::llround(v_ned.z() * 100.0));
    truth.xacc = static_cast<std::int16_t>(std::llround(specific_force_frd.x() / mav::kMilliG_m_s2));
    truth.yacc = static_cast<std::int16_t>(std::llround(specific_force_frd.y() / mav::kMilliG_m_s2));
    truth.zacc = static_cast<std::int16_t>(std::llround(specific_force_frd.z() / mav::kMilliG_m_s2));
    link_->send(truth, now_s);

    if (tickInLastPeriod(20'000'000)) {  // 50 Hz
      mav::AttitudeQuaternion attitude;
      attitude.time_boot_ms = time_boot_ms;
      attitude.q1 = truth.attitude_quaternion[0], attitude.q2 = truth.attitude_quaternion[1];
      attitude.q3 = truth.attitude_quaternion[2], attitude.q4 = truth.attitude_quaternion[3];
      attitude.rollspeed = truth.rollspeed, attitude.pitchspeed = truth.pitchspeed, attitude.yawspeed = truth.yawspeed;
      link_->send(attitude, now_s);
      mav::HighresImu imu;
      imu.time_usec = time_usec;
      imu.xacc = static_cast<float>(specific_force_frd.x()), imu.yacc = static_cast<float>(specific_force_frd.y());
      imu.zacc = static_cast<float>(specific_force_frd.z());
      imu.xgyro = truth.rollspeed, imu.ygyro = truth.pitchspeed, imu.zgyro = truth.yawspeed;
      imu.fields_updated = 0x3F;  // accelerometer and gyroscope
      link_->send(imu, now_s);
    }
    if (tickInLastPeriod(1'000'000'000)) {  // 1 Hz
      link_->send(commander_.heartbeat(), now_s);
      mav::SysStatus status;
      status.voltage_battery = UINT16_MAX;
      status.current_battery = -1;
      status.battery_remaining = -1;
      link_->send(status, now_s);
    }
  }

  double floor_z_;
  system::SimulatedVehicle vehicle_;
  std::int64_t control_ns_;
  std::int64_t time_ns_ = 0;
  mav::OffboardStateMachine commander_;
  std::unique_ptr<mav::Connection> link_;
  std::ofstream events_;
  mav::GeodeticOrigin origin_;
  std::uint32_t mode_ = 0;
  std::optional<double> land_z_;
  Eigen::Vector3d vision_position_error_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d vision_velocity_error_ = Eigen::Vector3d::Zero();
};

}  // namespace

CLI::App* addSitlCommand(CLI::App& app, SitlCommandOptions& options) {
  CLI::App* command = app.add_subcommand("sitl", "Fly the scenario's quadrotor as a PX4-like vehicle on a MAVLink link");
  command->footer("Starts armed and holding at the scenario's start; follows SET_POSITION_TARGET_LOCAL_NED in OFFBOARD "
                  "(accepted only while setpoints stream at >= 2 Hz) and holds where it is 0.5 s after they stop. "
                  "Writes vehicle.tlog and events.csv. Exit codes: 0 done (or Ctrl-C), 1 the simulation diverged, 2 bad input.");
  command->add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")->capture_default_str();
  addLinkOptions(*command, options.link,
                 "udpin://[HOST]:PORT to listen (PORT 0: any free port, printed) or udp://HOST:PORT to send to");
  command->add_option("--out", options.out_folder, "Output folder (default runs/<scenario>-sitl-<UTC time>)");
  command->add_option("--duration", options.duration, "Simulated seconds to fly (default: until Ctrl-C)");
  command->add_option("--speed", options.speed, "Simulated seconds per wall-clock second")->capture_default_str();
  return command;
}

int runSitlCommand(const SitlCommandOptions& options) {
  const scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  const system::TrackingLoopOptions loop_options = system::loopOptionsFor(scenario);
  std::string error;
  if (!loop_options.isValid(&error)) throw common::InputError(fmt::format("{}: loop options: {}", scenario.source, error));
  if (!(options.speed > 0.0 && std::isfinite(options.speed))) throw common::InputError("--speed must be a finite number > 0");
  if (options.duration && !(*options.duration > 0.0)) throw common::InputError("--duration must be > 0");
  const std::string folder = options.out_folder.value_or(defaultRunFolder(scenario.name + "-sitl"));
  std::filesystem::create_directories(folder);
  mav::UdpEndpoint endpoint;
  std::unique_ptr<mav::Connection> link = openLink(options.link, 1, mav::kCompIdAutopilot, scenario.seed,
                                                   (std::filesystem::path(folder) / "vehicle.tlog").string(), &endpoint);
  fmt::print("sitl: {} on {}://{}:{}, output {} (pid {})\n", scenario.name, endpoint.listen ? "udpin" : "udp", endpoint.host,
             endpoint.listen ? link->localPort() : endpoint.port, folder, ::getpid());
  std::fflush(stdout);

  SitlVehicle vehicle(scenario, loop_options, std::move(link), (std::filesystem::path(folder) / "events.csv").string());
  const StopOnSignal stop;
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&]() { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  while (!stop.requested() && !vehicle.diverged() && (!options.duration || vehicle.time_s() < *options.duration)) {
    // Real time: the link is read until this period's wall-clock deadline, then it is flown.
    const double deadline = (vehicle.time_s() + vehicle.controlPeriod_s()) / options.speed;
    do {
      vehicle.receive(wall(), std::max(0.0, deadline - wall()));
    } while (wall() < deadline && !stop.requested());
    vehicle.advance(wall());
  }
  const mav::ConnectionStats stats = vehicle.stats();
  fmt::print("sitl: {:.1f} s flown; {} frames sent, {} received ({} CRC errors, {} skipped bytes); link dropped {} of {} "
             "out, {} of {} in\n",
             vehicle.time_s(), stats.frames_sent, stats.parser.frames, stats.parser.crc_errors, stats.parser.skipped_bytes,
             stats.outgoing.dropped, stats.outgoing.offered, stats.incoming.dropped, stats.incoming.offered);
  if (stats.log_failures > 0) fmt::print("sitl: {} frames could not be written to vehicle.tlog (disk full?)\n", stats.log_failures);
  return vehicle.diverged() ? 1 : 0;
}

}  // namespace quadtrack::apps
