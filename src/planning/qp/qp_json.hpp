#pragma once
// A QpProblem as OSQP-form JSON (`quadtrack plan --dump-qp`, the oracle test's failure
// dumps): {"n", "m", "P" (upper triangle, CSC), "q", "A" (CSC), "l", "u"}, with ±1e30 for
// infinite bounds (JSON has no infinity), so that any solver can replay our problems, and
// we theirs (QpSolverOptions::primal_tolerance is absolute, in the units of the Bézier QP:
// a foreign problem with rows of 1e9 and more needs it raised).

#include <string>

#include <nlohmann/json.hpp>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::planning::qp {

/// The problem in OSQP's JSON form.
nlohmann::json qpToOsqpJson(const QpProblem& problem);

/// The problem from OSQP's JSON form, bounds at or beyond ±1e30 read as infinite; false,
/// with a message naming the key and what was expected, when the JSON is not a valid QP
/// (CSC arrays of the wrong length, unsorted or out-of-range indices, P below its
/// diagonal, non-finite data, l > u).
bool qpFromOsqpJson(const nlohmann::json& json, QpProblem* problem, std::string* error);

/// The problem in an OSQP-form JSON file; throws common::InputError naming the file and
/// the key when the file cannot be read or parsed or holds no valid QP.
QpProblem readOsqpJsonFile(const std::string& path);

}  // namespace quadtrack::planning::qp
