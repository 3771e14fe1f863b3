#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "mavlink/connection.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/ned_enu.hpp"
#include "mavlink/offboard_state_machine.hpp"
#include "mavlink/px4_modes.hpp"
#include "mavlink/tlog.hpp"
#include "scenario/scenario.hpp"
#include "support/command_output.hpp"

// `quadtrack sitl` as a process on the loopback, and this test as its companion: the
// offboard handshake as PX4 wants it, a setpoint flown to, and the hold when the setpoints
// stop (the timing of the hold itself is the state machine's, tested with exact times in
// mavlink_tests; here the wall clock only paces the flight).

namespace quadtrack::apps {
namespace {

namespace fs = std::filesystem;
namespace mav = quadtrack::mavlink;
using Clock = std::chrono::steady_clock;

// The companion's view of the vehicle.
struct Observed {
  std::optional<mav::CommandAck> ack;
  std::optional<mav::LocalPositionNed> position;
  std::optional<mav::Heartbeat> heartbeat;
  std::vector<std::string> texts;
  int hil_states = 0;
};

class Companion {
 public:
  Companion(std::uint16_t port, Clock::time_point start) : start_(start) {
    std::string error;
    mav::ConnectionOptions options;
    options.system_id = 1;
    options.component_id = mav::kCompIdOnboardComputer;
    link_ = mav::Connection::open({"127.0.0.1", port, false}, options, &error);
    EXPECT_NE(link_, nullptr) << error;
  }
  bool ok() const { return link_ != nullptr; }
  double now() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Reads for `seconds`, streaming a setpoint at 50 Hz when given one.
  void run(double seconds, const std::optional<mav::SetPositionTargetLocalNed>& setpoint) {
    const double end = now() + seconds;
    double next_setpoint = now();
    while (now() < end) {
      if (setpoint && now() >= next_setpoint) {
        link_->send(*setpoint, now());
        next_setpoint += 0.02;
      }
      for (const mav::Frame& frame : link_->poll(now(), 0.005)) observe(frame);
    }
  }
  // Sends a command and reads until its acknowledgement (or 2 s).
  std::optional<mav::CommandAck> command(const mav::CommandLong& command, const std::optional<mav::SetPositionTargetLocalNed>& setpoint) {
    seen_.ack.reset();
    link_->send(command, now());
    for (int k = 0; k < 100 && !seen_.ack; ++k) run(0.02, setpoint);
    return seen_.ack;
  }
  void heartbeat() {
    mav::Heartbeat heartbeat;
    heartbeat.type = mav::kMavTypeOnboardController;
    heartbeat.autopilot = mav::kMavAutopilotInvalid;
    link_->send(heartbeat, now());
  }
  const Observed& seen() const { return seen_; }

 private:
  void observe(const mav::Frame& frame) {
    const mav::MessageCatalog& catalog = link_->catalog();
    if (auto ack = mav::decodeMessage<mav::CommandAck>(frame, catalog)) seen_.ack = ack;
    if (auto position = mav::decodeMessage<mav::LocalPositionNed>(frame, catalog)) seen_.position = position;
    if (auto heartbeat = mav::decodeMessage<mav::Heartbeat>(frame, catalog)) seen_.heartbeat = heartbeat;
    if (auto text = mav::decodeMessage<mav::StatusText>(frame, catalog)) {
      seen_.texts.emplace_back(text->text.data(), strnlen(text->text.data(), text->text.size()));
    }
    if (mav::decodeMessage<mav::HilStateQuaternion>(frame, catalog)) ++seen_.hil_states;
  }

  Clock::time_point start_;
  std::unique_ptr<mav::Connection> link_;
  Observed seen_;
};

mav::CommandLong setMode(mav::Px4MainMode main) {
  mav::CommandLong command;
  command.target_system = 1;
  command.target_component = mav::kCompIdAutopilot;
  command.command = mav::kCmdDoSetMode;
  command.param1 = mav::kModeFlagCustomModeEnabled;
  command.param2 = static_cast<float>(main);
  return command;
}

Eigen::Vector3d positionOf(const mav::LocalPositionNed& p) { return {p.x, p.y, p.z}; }

// `quadtrack sitl ARGUMENTS` on a free loopback port, as a child whose output the pipe
// reads, with its port and pid from its first line (0 when it printed none). Its duration
// is set long, so that a slow start (the sanitizer builds) cannot end it early, and the
// test stops it with Ctrl-C (SIGINT) as a user would.
struct SitlProcess {
  FILE* output = nullptr;
  std::uint16_t port = 0;
  pid_t pid = 0;
};
SitlProcess startSitl(const std::string& arguments) {
  const std::string command = "exec " + std::string(QUADTRACK_CLI) + " sitl " + arguments + " --mavlink udpin://127.0.0.1:0 2>&1";
  SitlProcess sitl;
  sitl.output = popen(command.c_str(), "r");
  std::array<char, 512> line{};
  if (sitl.output == nullptr || std::fgets(line.data(), line.size(), sitl.output) == nullptr) return sitl;
  const std::string first(line.data());
  const std::size_t colon = first.find("127.0.0.1:");
  const std::size_t pid = first.find("(pid ");
  if (colon != std::string::npos) sitl.port = static_cast<std::uint16_t>(std::stoi(first.substr(colon + 10)));
  if (pid != std::string::npos) sitl.pid = static_cast<pid_t>(std::stol(first.substr(pid + 5)));
  return sitl;
}

// The rest of a child's output, and whether it exited with 0.
std::pair<std::string, bool> finish(FILE* child) {
  std::string rest;
  std::array<char, 512> line{};
  while (std::fgets(line.data(), line.size(), child) != nullptr) rest += line.data();
  const int status = pclose(child);
  return {rest, test::exitCodeOf(status) == 0};
}

TEST(Sitl, EntersOffboardOnlyWithAStreamFliesTheSetpointAndHoldsWhenItStops) {
  const fs::path folder = fs::temp_directory_path() / ("quadtrack_sitl_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  const SitlProcess sitl = startSitl("paper_open_room --duration 60 --out " + folder.string());
  ASSERT_NE(sitl.output, nullptr);
  ASSERT_GT(sitl.port, 0);
  ASSERT_GT(sitl.pid, 0);
  FILE* vehicle = sitl.output;
  const std::uint16_t port = sitl.port;
  const Clock::time_point start = Clock::now();

  Companion companion(port, start);
  ASSERT_TRUE(companion.ok());
  companion.heartbeat();
  companion.run(1.2, std::nullopt);  // the vehicle's 1 Hz heartbeat included
  ASSERT_TRUE(companion.seen().position.has_value()) << "no telemetry from the vehicle";
  const Eigen::Vector3d start_ned = positionOf(*companion.seen().position);
  EXPECT_GT(companion.seen().hil_states, 50);  // the truth streams at the control rate
  ASSERT_TRUE(companion.seen().heartbeat.has_value());
  EXPECT_EQ(mav::px4ModeName(companion.seen().heartbeat->custom_mode), "AUTO.LOITER");  // armed, holding
  EXPECT_NE(companion.seen().heartbeat->base_mode & mav::kModeFlagSafetyArmed, 0);

  // Without setpoints PX4 refuses OFFBOARD.
  std::optional<mav::CommandAck> ack = companion.command(setMode(mav::Px4MainMode::kOffboard), std::nullopt);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->result, mav::kResultTemporarilyRejected);
  EXPECT_EQ(ack->target_component, mav::kCompIdOnboardComputer);

  // A setpoint 1 m east (NED y) of the start, streamed first, then OFFBOARD.
  mav::SetPositionTargetLocalNed setpoint;
  setpoint.target_system = 1;
  setpoint.target_component = mav::kCompIdAutopilot;
  setpoint.type_mask = mav::type_mask::kIgnoreYawRate;
  const Eigen::Vector3d goal_ned = start_ned + Eigen::Vector3d(0.0, 1.0, 0.0);
  setpoint.x = static_cast<float>(goal_ned.x()), setpoint.y = static_cast<float>(goal_ned.y()), setpoint.z = static_cast<float>(goal_ned.z());
  setpoint.yaw = static_cast<float>(mav::yawNedFromEnu(0.0));
  companion.run(0.5, setpoint);
  ack = companion.command(setMode(mav::Px4MainMode::kOffboard), setpoint);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->result, mav::kResultAccepted);
  companion.run(4.0, setpoint);
  ASSERT_TRUE(companion.seen().heartbeat.has_value());
  EXPECT_EQ(mav::px4ModeName(companion.seen().heartbeat->custom_mode), "OFFBOARD");
  const Eigen::Vector3d reached = positionOf(*companion.seen().position);
  EXPECT_LT((reached - goal_ned).norm(), 0.1) << "at " << reached.transpose() << ", asked " << goal_ned.transpose();

  // Setpoints stop: the vehicle says it holds, and stays put.
  companion.run(0.8, std::nullopt);
  const auto& texts = companion.seen().texts;
  EXPECT_TRUE(std::any_of(texts.begin(), texts.end(), [](const std::string& t) { return t.find("offboard lost") != std::string::npos; }));
  const Eigen::Vector3d held = positionOf(*companion.seen().position);
  companion.run(2.0, std::nullopt);
  EXPECT_LT((positionOf(*companion.seen().position) - held).norm(), 0.3);
  EXPECT_LT((held - goal_ned).norm(), 0.3);

  ::kill(sitl.pid, SIGINT);
  const auto [rest, exited_ok] = finish(vehicle);
  EXPECT_TRUE(exited_ok) << rest;
  EXPECT_NE(rest.find("mode OFFBOARD"), std::string::npos) << rest;
  EXPECT_NE(rest.find("mode AUTO.LOITER"), std::string::npos) << rest;
  // The vehicle's log holds both directions: our setpoints among its telemetry.
  const std::vector<mav::TlogRecord> records = mav::readTlog((folder / "vehicle.tlog").string());
  int setpoints = 0;
  for (const mav::TlogRecord& record : records) setpoints += record.frame[7] == mav::SetPositionTargetLocalNed::kId ? 1 : 0;
  EXPECT_GT(setpoints, 150);
  std::ifstream events(folder / "events.csv");
  std::stringstream contents;
  contents << events.rdbuf();
  EXPECT_NE(contents.str().find("offboard lost"), std::string::npos);
  fs::remove_all(folder);
}

// The run's summary.json as JSON.
nlohmann::json summaryOf(const fs::path& folder) {
  std::ifstream in(folder / "summary.json");
  return nlohmann::json::parse(in);
}

// The acceptance's first case, shortened: paper_open_room with sitl and fly as two processes
// on the loopback, against the same scenario in one process; the setpoint stream's rate
// from the companion's .tlog, which node-mavlink decodes whole.
TEST(Fly, TracksThroughSitlAsWellAsInOneProcess) {
  const fs::path folder = fs::temp_directory_path() / ("quadtrack_fly_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  const std::string cli = QUADTRACK_CLI;
  const std::string common = " paper_open_room --odometry truth --target truth --duration 12 --no-plots --out ";
  ASSERT_EQ(std::system((cli + " run" + common + (folder / "one").string() + " > /dev/null 2>&1").c_str()), 0);
  const SitlProcess sitl = startSitl("paper_open_room --duration 120 --out " + (folder / "vehicle").string());
  ASSERT_NE(sitl.output, nullptr);
  ASSERT_GT(sitl.port, 0);
  ASSERT_GT(sitl.pid, 0);
  const std::uint16_t port = sitl.port;
  const int fly = std::system((cli + " fly" + common + (folder / "two").string() + " --mavlink udp://127.0.0.1:" +
                               std::to_string(port) + " > " + (folder / "fly.log").string() + " 2>&1").c_str());
  ::kill(sitl.pid, SIGINT);
  EXPECT_TRUE(finish(sitl.output).second);
  ASSERT_EQ(fly, 0);
  const nlohmann::json one = summaryOf(folder / "one");
  const nlohmann::json two = summaryOf(folder / "two");
  const double error_one = one["tracking_error_xy"]["mean"];
  const double error_two = two["tracking_error_xy"]["mean"];
  EXPECT_LT(std::abs(error_two - error_one), 0.1 * error_one) << error_one << " in one process, " << error_two << " over MAVLink";
  EXPECT_EQ(two["collisions"], 0);
  // The setpoints the companion sent, at 50 Hz within 5 % over the whole stream.
  std::vector<std::uint64_t> times;
  for (const mav::TlogRecord& record : mav::readTlog((folder / "two" / "companion.tlog").string())) {
    const std::uint32_t id = record.frame[7] | (record.frame[8] << 8) | (record.frame[9] << 16);
    if (id == mav::SetPositionTargetLocalNed::kId && record.frame[6] == mav::kCompIdOnboardComputer) times.push_back(record.time_us);
  }
  ASSERT_GT(times.size(), 500u);
  const double rate_hz = static_cast<double>(times.size() - 1) / (static_cast<double>(times.back() - times.front()) * 1e-6);
  EXPECT_NEAR(rate_hz, 50.0, 2.5);
  std::printf("[ fly      ] tracking error %.3f m over MAVLink, %.3f m in one process; setpoints at %.2f Hz\n", error_two,
              error_one, rate_hz);
  // The flight's whole log, read by node-mavlink (written by others): every record valid.
  const std::size_t records = mav::readTlog((folder / "two" / "companion.tlog").string()).size();
  const std::string node = "node " + std::string(QUADTRACK_SOURCE_DIR) + "/tests/mavlink/node/interop.js decode " +
                           (folder / "two" / "companion.tlog").string() + " --tlog";
  const test::CommandOutput decoded = test::runCommand(node);
  ASSERT_EQ(decoded.exit_code, 0) << decoded.output.substr(0, 2000);
  std::string output = decoded.output;
  while (!output.empty() && output.back() == '\n') output.pop_back();
  const nlohmann::json summary = nlohmann::json::parse(output.substr(output.rfind('\n') + 1))["summary"];
  EXPECT_EQ(summary["valid"], records);
  EXPECT_EQ(summary["invalid"], 0);
  fs::remove_all(folder);
}

TEST(Sitl, RefusesABadLinkAddress) {
  const test::CommandOutput refused = test::runCli("sitl paper_open_room --mavlink tcp://x:1");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;  // bad input, not a failure
  EXPECT_NE(refused.output.find("--mavlink"), std::string::npos) << refused.output;
}

}  // namespace
}  // namespace quadtrack::apps
