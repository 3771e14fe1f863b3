// The OSQP-form JSON of QpProblem: what qpToOsqpJson writes reads back to the same
// problem, the committed dumps of bench_qp read and solve, and each kind of malformed
// input is refused with a message naming the key.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "planning/qp/qp_json.hpp"
#include "planning/qp/qp_solver.hpp"

namespace quadtrack::planning::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// min ½(4x0² + 2x0x1 + 2x1²) + x0 + x1 s.t. x0 + x1 = 1, x0 ≥ 0.5, x1 ≤ 2, one free row.
QpProblem exampleQp() {
  Eigen::MatrixXd P(2, 2);
  P << 4.0, 1.0, 0.0, 2.0;
  Eigen::MatrixXd A(4, 2);
  A << 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 3.0, -1.0;
  QpProblem problem;
  problem.P = P.sparseView();
  problem.q = Eigen::Vector2d(1.0, 1.0);
  problem.A = A.sparseView();
  problem.l = Eigen::Vector4d(1.0, 0.5, -kInf, -kInf);
  problem.u = Eigen::Vector4d(1.0, kInf, 2.0, kInf);
  return problem;
}

std::string readError(const nlohmann::json& json) {
  QpProblem problem;
  std::string error;
  if (qpFromOsqpJson(json, &problem, &error)) return "accepted";
  return error;
}

std::filesystem::path dumpFolder() {
  return std::filesystem::path(QUADTRACK_SOURCE_DIR) / "tests" / "planning" / "data" / "qp_dumps";
}

TEST(QpJson, WhatIsWrittenReadsBackExactly) {
  const QpProblem problem = exampleQp();
  // Through text, as a dump file goes: doubles print with round-trip precision.
  const nlohmann::json json = nlohmann::json::parse(qpToOsqpJson(problem).dump());
  QpProblem read;
  std::string error;
  ASSERT_TRUE(qpFromOsqpJson(json, &read, &error)) << error;
  EXPECT_EQ(Eigen::MatrixXd(read.P), Eigen::MatrixXd(problem.P));
  EXPECT_EQ(Eigen::MatrixXd(read.A), Eigen::MatrixXd(problem.A));
  EXPECT_EQ(read.q, problem.q);
  EXPECT_EQ(read.l, problem.l);  // ±1e30 back to ±infinity
  EXPECT_EQ(read.u, problem.u);
}

TEST(QpJson, LowerTriangleOfPIsNotWritten) {
  QpProblem problem = exampleQp();
  Eigen::MatrixXd full(2, 2);
  full << 4.0, 1.0, 1.0, 2.0;
  problem.P = full.sparseView();
  QpProblem read;
  std::string error;
  ASSERT_TRUE(qpFromOsqpJson(qpToOsqpJson(problem), &read, &error)) << error;
  EXPECT_EQ(read.P.nonZeros(), 3);
  EXPECT_EQ(read.objective(Eigen::Vector2d(1.0, 2.0)), problem.objective(Eigen::Vector2d(1.0, 2.0)));
}

TEST(QpJson, MalformedInputIsRefusedNamingTheKey) {
  const nlohmann::json good = qpToOsqpJson(exampleQp());
  auto with = [&](const nlohmann::json::json_pointer& pointer, const nlohmann::json& value) {
    nlohmann::json json = good;
    json[pointer] = value;
    return readError(json);
  };
  auto without = [&](const std::string& key) {
    nlohmann::json json = good;
    json.erase(key);
    return readError(json);
  };
  EXPECT_EQ(readError(nlohmann::json::array()), "expected a JSON object with n, m, P, q, A, l and u");
  EXPECT_EQ(without("n"), "missing key \"n\"");
  EXPECT_EQ(without("u"), "missing key \"u\"");
  EXPECT_EQ(with("/n"_json_pointer, -1), "\"n\": expected an integer in [0, 2^31), got -1");
  EXPECT_EQ(with("/m"_json_pointer, 2.5), "\"m\": expected an integer in [0, 2^31), got 2.5");
  EXPECT_EQ(with("/P"_json_pointer, 3), "\"P\": expected an object with indptr, indices and data");
  EXPECT_EQ(with("/P/indptr"_json_pointer, {0, 1}), "\"P.indptr\": expected an array of 3 integers");
  EXPECT_EQ(with("/P/indptr"_json_pointer, {1, 2, 3}), "\"P.indptr\"[0]: expected 0");
  EXPECT_EQ(with("/P/indptr"_json_pointer, {0, 2, 1}), "\"P.indptr\"[2]: expected a non-decreasing array");
  EXPECT_EQ(with("/A/indices/0"_json_pointer, 4), "\"A.indices\"[0]: expected an integer in [0, 3], got 4");
  EXPECT_EQ(with("/A/indices/1"_json_pointer, 0), "\"A.indices\"[1]: rows of column 0 must increase");
  EXPECT_EQ(with("/A/data/2"_json_pointer, "x"), "\"A.data\"[2]: expected a finite number, got \"x\"");
  EXPECT_EQ(with("/q"_json_pointer, {1.0}), "\"q\": expected an array of 2 numbers");
  EXPECT_EQ(with("/l/2"_json_pointer, nullptr), "\"l\"[2]: expected a finite number, got null");
  // nlohmann writes a non-finite double as null.
  EXPECT_EQ(with("/q/0"_json_pointer, INFINITY), "\"q\"[0]: expected a finite number, got null");
  // A huge m with short bounds: refused from the bounds, before A is built with m rows.
  nlohmann::json huge = good;
  huge["m"] = 2147483647;
  EXPECT_EQ(readError(huge), "\"l\": expected an array of 2147483647 numbers");
  EXPECT_EQ(with("/l/0"_json_pointer, 3.0), "\"l\"[0] = 3 exceeds \"u\"[0] = 1");
  EXPECT_EQ(with("/l/2"_json_pointer, 3.0), "\"l\"[2] = 3 exceeds \"u\"[2] = 2");
  // P's column 0 holding row 1: below the diagonal.
  nlohmann::json lower = good;
  lower["P"] = {{"indptr", {0, 2, 3}}, {"indices", {0, 1, 1}}, {"data", {4.0, 1.0, 2.0}}};
  EXPECT_EQ(readError(lower), "\"P\": entry (1, 0) lies below the diagonal; expected the upper triangle");
  // A non-decreasing indptr whose last entry disagrees with the data.
  EXPECT_EQ(with("/A/indptr"_json_pointer, {0, 3, 5}), "\"A.indices\": expected an array of 5 integers");
}

TEST(QpJson, AFileErrorNamesTheFile) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "quadtrack_test_qp_json_bad.json";
  {
    std::FILE* out = std::fopen(file.c_str(), "w");
    ASSERT_NE(out, nullptr);
    std::fputs("{\"n\": 2, \"m\": 0", out);
    std::fclose(out);
  }
  try {
    readOsqpJsonFile(file.string());
    ADD_FAILURE() << "a torn file was read";
  } catch (const common::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": not JSON", 0), 0u) << e.what();
  }
  std::filesystem::remove(file);
  EXPECT_THROW(readOsqpJsonFile((dumpFolder() / "no_such_dump.json").string()), common::InputError);
  // A number beyond a double is not a parse error to nlohmann but still bad input here.
  {
    std::FILE* out = std::fopen(file.c_str(), "w");
    ASSERT_NE(out, nullptr);
    std::fputs("{\"n\": 1, \"m\": 0, \"q\": [1e400]}", out);
    std::fclose(out);
  }
  EXPECT_THROW(readOsqpJsonFile(file.string()), common::InputError);
  std::filesystem::remove(file);
}

// The 36 committed dumps (scripts/dump-qp-set.sh): each reads, writes back to the same
// JSON, and solves to optimality (the oracle test compares their optima with Ipopt's).
TEST(QpJson, TheCommittedDumpsReadWriteBackAndSolve) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dumpFolder())) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const QpProblem problem = readOsqpJsonFile(entry.path().string());
    const nlohmann::json original = nlohmann::json::parse(common::readFile(entry.path().string(), 1 << 24));
    EXPECT_EQ(qpToOsqpJson(problem), original) << entry.path();
    const QpResult result = QpSolver().solve(problem);
    EXPECT_TRUE(result.ok()) << entry.path() << ": " << toString(result.status) << " " << result.message;
  }
  EXPECT_EQ(files, 36);
}

// The default tolerance is chosen for the trajectory, not for the residuals: on every
// dumped replan QP the cost is within the tolerance of its optimum (relative; the solution
// at a tolerance of 1e-10). Control points are not compared: the band's slacks and the
// length term leave directions in which the cost is almost flat. (Bounds are kept to
// primal_tolerance by construction: solve() reports anything worse as not optimal.)
TEST(QpJson, TheDefaultToleranceKeepsTheCostWithinItOfTheOptimum) {
  QpSolverOptions tight;
  tight.tolerance = 1e-10;
  double worst_cost = 0.0;
  for (const auto& entry : std::filesystem::directory_iterator(dumpFolder())) {
    if (entry.path().extension() != ".json") continue;
    const QpProblem problem = readOsqpJsonFile(entry.path().string());
    const QpResult reference = QpSolver(tight).solve(problem);
    const QpResult result = QpSolver().solve(problem);
    ASSERT_TRUE(reference.ok() && result.ok()) << entry.path();
    const double cost = (result.objective - reference.objective) / (1.0 + std::abs(reference.objective));
    EXPECT_LE(std::abs(cost), QpSolverOptions{}.tolerance) << entry.path();
    worst_cost = std::max(worst_cost, std::abs(cost));
  }
  std::printf("largest relative cost difference %.3g\n", worst_cost);
}

}  // namespace
}  // namespace quadtrack::planning::qp
