#pragma once
// A QpProblem as OSQP-form JSON (`quadtrack plan --dump-qp`, the oracle test's failure
// dumps): {"n", "m", "P" (upper triangle, CSC), "q", "A" (CSC), "l", "u"}, with ±1e30 for
// infinite bounds (JSON has no infinity), so that any solver can replay our problems.

#include <nlohmann/json.hpp>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::planning::qp {

/// The problem in OSQP's JSON form.
nlohmann::json qpToOsqpJson(const QpProblem& problem);

}  // namespace quadtrack::planning::qp
