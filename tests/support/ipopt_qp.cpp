#include "support/ipopt_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::test {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using planning::qp::QpProblem;

// Ipopt's stand-in for "no bound" (its nlp_lower/upper_bound_inf, set explicitly below so
// that the two agree); any |bound| at least this large is treated as absent.
constexpr Number kIpoptInfinity = 1e19;

Number toIpoptBound(double bound) {
  if (std::isinf(bound)) return bound > 0.0 ? kIpoptInfinity : -kIpoptInfinity;
  return bound;
}

const char* returnStatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown Ipopt status";
}

// A sparse matrix as coordinate triplets, in one fixed order: Ipopt asks for the
// structure once and then for values only, which must come in the same order.
struct Triplets {
  std::vector<Index> rows;
  std::vector<Index> cols;
  std::vector<Number> values;
};

// The QP as an Ipopt TNLP. Rows of A with a single entry are bounds on one variable and go
// to Ipopt as variable bounds (it treats those without a row in its KKT system); the other
// rows are the constraints g(x) = A_g x. Only the upper triangle of P is read; Ipopt wants
// the lower triangle of the symmetric Hessian, so entry (r, c), r ≤ c, becomes (c, r).
class QpTnlp final : public Ipopt::TNLP {
 public:
  QpTnlp(const QpProblem& problem, IpoptQpResult& result) : problem_(problem), result_(result) {
    const auto n = static_cast<std::size_t>(problem.variables());
    const auto m = static_cast<std::size_t>(problem.constraints());
    for (Eigen::Index col = 0; col < problem.P.outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(problem.P, col); it; ++it) {
        if (it.row() > it.col()) continue;  // the lower triangle is not part of the problem
        hessian_.rows.push_back(static_cast<Index>(it.col()));
        hessian_.cols.push_back(static_cast<Index>(it.row()));
        hessian_.values.push_back(it.value());
      }
    }

    // Entries per row, ignoring explicit zeros (they constrain nothing).
    std::vector<int> entries(m, 0);
    for (Eigen::Index col = 0; col < problem.A.outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(problem.A, col); it; ++it) {
        if (it.value() != 0.0) ++entries[static_cast<std::size_t>(it.row())];
      }
    }
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    x_lower_.assign(n, -kInfinity);
    x_upper_.assign(n, kInfinity);
    std::vector<Index> general_index(m, -1);
    for (std::size_t i = 0; i < m; ++i) {
      if (entries[i] <= 1) continue;
      general_index[i] = static_cast<Index>(general_rows_.size());
      general_rows_.push_back(static_cast<Eigen::Index>(i));
    }
    for (Eigen::Index col = 0; col < problem.A.outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(problem.A, col); it; ++it) {
        const auto row = static_cast<std::size_t>(it.row());
        if (it.value() == 0.0) continue;
        if (entries[row] == 1) {
          // l ≤ a x ≤ u as a bound on x (the sides swap for a < 0); several rows intersect.
          const double a = it.value();
          const double lo = (a > 0.0 ? problem.l[it.row()] : problem.u[it.row()]) / a;
          const double hi = (a > 0.0 ? problem.u[it.row()] : problem.l[it.row()]) / a;
          x_lower_[static_cast<std::size_t>(col)] = std::max(x_lower_[static_cast<std::size_t>(col)], lo);
          x_upper_[static_cast<std::size_t>(col)] = std::min(x_upper_[static_cast<std::size_t>(col)], hi);
          continue;
        }
        jacobian_.rows.push_back(general_index[row]);
        jacobian_.cols.push_back(static_cast<Index>(col));
        jacobian_.values.push_back(it.value());
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      // A row with no entries holds when 0 lies in [l, u]; Ipopt cannot express it.
      if (entries[i] == 0 && (problem.l[static_cast<Eigen::Index>(i)] > 0.0 || problem.u[static_cast<Eigen::Index>(i)] < 0.0)) {
        conflict_ = fmt::format("row {} has no entries and excludes 0", i);
      }
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (x_lower_[j] > x_upper_[j]) conflict_ = fmt::format("the single-entry rows of variable {} exclude each other", j);
    }

    // Scaling (Ipopt's user-scaling): each variable by sqrt(P_jj), so that the Hessian has
    // a unit diagonal, then each constraint row to unit ∞-norm. P entries reach 1e13 for
    // short segments (the snap cost grows as 1 / duration⁷); there, without scaling or with
    // Ipopt's gradient-based one (which only scales f to a gradient of 100 at x = 0),
    // Ipopt mostly ended in Restoration_Failed, and where it succeeded its objectives
    // differed from the scaled run's by up to 2e-4 relative.
    variable_scale_.assign(n, 1.0);
    for (std::size_t k = 0; k < hessian_.values.size(); ++k) {
      if (hessian_.rows[k] == hessian_.cols[k] && hessian_.values[k] > 1.0) {
        variable_scale_[static_cast<std::size_t>(hessian_.rows[k])] = std::sqrt(hessian_.values[k]);
      }
    }
    row_scale_.assign(general_rows_.size(), 0.0);
    for (std::size_t k = 0; k < jacobian_.values.size(); ++k) {
      double& scale = row_scale_[static_cast<std::size_t>(jacobian_.rows[k])];
      scale = std::max(scale, std::abs(jacobian_.values[k]) / variable_scale_[static_cast<std::size_t>(jacobian_.cols[k])]);
    }
    for (double& scale : row_scale_) scale = 1.0 / scale;  // every general row has an entry
  }

  /// Why the bounds are contradictory before any iteration (empty when they are not).
  const std::string& conflict() const { return conflict_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Index>(problem_.variables());
    m = static_cast<Index>(general_rows_.size());
    nnz_jac_g = static_cast<Index>(jacobian_.values.size());
    nnz_h_lag = static_cast<Index>(hessian_.values.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = toIpoptBound(x_lower_[static_cast<std::size_t>(j)]);
      x_u[j] = toIpoptBound(x_upper_[static_cast<std::size_t>(j)]);
    }
    for (Index i = 0; i < m; ++i) {
      const Eigen::Index row = general_rows_[static_cast<std::size_t>(i)];
      g_l[i] = toIpoptBound(problem_.l[row]);
      g_u[i] = toIpoptBound(problem_.u[row]);
    }
    return true;
  }

  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling,
                              bool& use_g_scaling, Index m, Number* g_scaling) override {
    obj_scaling = 1.0;
    use_x_scaling = true;
    use_g_scaling = true;
    for (Index j = 0; j < n; ++j) x_scaling[j] = variable_scale_[static_cast<std::size_t>(j)];
    for (Index i = 0; i < m; ++i) g_scaling[i] = row_scale_[static_cast<std::size_t>(i)];
    return true;
  }

  bool get_constraints_linearity(Index m, LinearityType* const_types) override {
    for (Index i = 0; i < m; ++i) const_types[i] = LINEAR;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* /*z_L*/, Number* /*z_U*/,
                          Index /*m*/, bool init_lambda, Number* /*lambda*/) override {
    // Only a primal start is provided (warm_start_init_point stays "no").
    if (!init_x || init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool /*new_x*/, Number& obj_value) override {
    obj_value = problem_.objective(Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool /*new_x*/, Number* grad_f) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = problem_.P.selfadjointView<Eigen::Upper>() * xv + problem_.q;
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index m, Number* g) override {
    for (Index i = 0; i < m; ++i) g[i] = 0.0;
    for (std::size_t k = 0; k < jacobian_.values.size(); ++k) {
      g[jacobian_.rows[k]] += jacobian_.values[k] * x[jacobian_.cols[k]];
    }
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* /*x*/, bool /*new_x*/, Index /*m*/, Index nele_jac, Index* iRow,
                  Index* jCol, Number* values) override {
    return copyTriplets(jacobian_, 1.0, nele_jac, iRow, jCol, values);
  }

  bool eval_h(Index /*n*/, const Number* /*x*/, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* /*lambda*/, bool /*new_lambda*/, Index nele_hess, Index* iRow, Index* jCol,
              Number* values) override {
    // The constraints are linear, so the Hessian of the Lagrangian is obj_factor · P.
    return copyTriplets(hessian_, obj_factor, nele_hess, iRow, jCol, values);
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* x, const Number* /*z_L*/,
                         const Number* /*z_U*/, Index /*m*/, const Number* /*g*/, const Number* /*lambda*/,
                         Number /*obj_value*/, const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    result_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    // Recomputed rather than taken from Ipopt, whose obj_value is in its own scaling
    // history; this is the very function our solver reports.
    result_.objective = problem_.objective(result_.x);
  }

 private:
  // The structure on the first call (values == nullptr), the values (times factor) after.
  static bool copyTriplets(const Triplets& triplets, Number factor, Index count, Index* rows, Index* cols,
                           Number* values) {
    if (static_cast<std::size_t>(count) != triplets.values.size()) return false;
    for (Index k = 0; k < count; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (values == nullptr) {
        rows[k] = triplets.rows[i];
        cols[k] = triplets.cols[i];
      } else {
        values[k] = factor * triplets.values[i];
      }
    }
    return true;
  }

  const QpProblem& problem_;
  IpoptQpResult& result_;
  Triplets hessian_;
  Triplets jacobian_;                     ///< the general rows, renumbered 0..
  std::vector<Eigen::Index> general_rows_;  ///< their rows in A
  std::vector<double> x_lower_;           ///< from the single-entry rows; ±infinity when none
  std::vector<double> x_upper_;
  std::vector<double> variable_scale_;
  std::vector<double> row_scale_;
  std::string conflict_;
};

struct IpoptRun {
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  int iterations = 0;
};

IpoptQpStatus toStatus(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level: return IpoptQpStatus::kOptimal;
    case Ipopt::Infeasible_Problem_Detected: return IpoptQpStatus::kInfeasible;
    default: return IpoptQpStatus::kOther;
  }
}

// One Ipopt solve of the TNLP with a fresh application (and so fresh options).
IpoptRun runIpopt(const Ipopt::SmartPtr<Ipopt::TNLP>& tnlp, const IpoptQpOptions& options, const char* scaling) {
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& ipopt = *app->Options();
  ipopt.SetStringValue("sb", "yes");  // no banner on stdout
  ipopt.SetIntegerValue("print_level", options.print_level);
  ipopt.SetNumericValue("tol", options.tolerance);
  ipopt.SetNumericValue("constr_viol_tol", options.constraint_violation_tolerance);
  ipopt.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  ipopt.SetNumericValue("acceptable_constr_viol_tol", options.constraint_violation_tolerance);
  ipopt.SetNumericValue("acceptable_compl_inf_tol", options.constraint_violation_tolerance);
  ipopt.SetNumericValue("bound_relax_factor", options.bound_relax_factor);
  ipopt.SetIntegerValue("max_iter", options.max_iterations);
  ipopt.SetIntegerValue("max_resto_iter", options.max_restoration_iterations);
  ipopt.SetStringValue("mu_strategy", options.mu_strategy);
  ipopt.SetStringValue("linear_solver", "mumps");
  ipopt.SetStringValue("nlp_scaling_method", scaling);
  // The QP's derivatives are constant: Ipopt evaluates them once and skips re-assembly.
  ipopt.SetStringValue("hessian_constant", "yes");
  ipopt.SetStringValue("jac_c_constant", "yes");
  ipopt.SetStringValue("jac_d_constant", "yes");
  ipopt.SetNumericValue("nlp_lower_bound_inf", -kIpoptInfinity);
  ipopt.SetNumericValue("nlp_upper_bound_inf", kIpoptInfinity);

  IpoptRun run;
  // "" skips the ipopt.opt file Initialize() would otherwise read from the working
  // directory, so a stray file cannot change the oracle.
  run.status = app->Initialize("");
  if (run.status == Ipopt::Solve_Succeeded) run.status = app->OptimizeTNLP(tnlp);
  if (Ipopt::IsValid(app->Statistics())) run.iterations = app->Statistics()->IterationCount();
  return run;
}

}  // namespace

bool IpoptQpOptions::isValid(std::string* error) const {
  if (!(tolerance > 0.0 && tolerance < 1.0)) return common::reportInvalid(error, "ipopt.tolerance must lie in (0, 1)");
  if (!(constraint_violation_tolerance > 0.0) || !std::isfinite(constraint_violation_tolerance)) {
    return common::reportInvalid(error, "ipopt.constraint_violation_tolerance must be > 0");
  }
  if (!(acceptable_tolerance >= tolerance && acceptable_tolerance < 1.0)) {
    return common::reportInvalid(error, "ipopt.acceptable_tolerance must lie in [tolerance, 1)");
  }
  if (!(bound_relax_factor >= 0.0) || !std::isfinite(bound_relax_factor)) {
    return common::reportInvalid(error, "ipopt.bound_relax_factor must be >= 0");
  }
  if (max_iterations < 0) return common::reportInvalid(error, "ipopt.max_iterations must be >= 0");
  if (max_restoration_iterations < 0) return common::reportInvalid(error, "ipopt.max_restoration_iterations must be >= 0");
  if (mu_strategy != "adaptive" && mu_strategy != "monotone") {
    return common::reportInvalid(error, fmt::format("ipopt.mu_strategy must be adaptive or monotone, got {}", mu_strategy));
  }
  if (print_level < 0 || print_level > 12) return common::reportInvalid(error, "ipopt.print_level must be 0..12");
  return true;
}

const char* toString(IpoptQpStatus status) {
  switch (status) {
    case IpoptQpStatus::kOptimal: return "optimal";
    case IpoptQpStatus::kInfeasible: return "infeasible";
    case IpoptQpStatus::kOther: return "other";
  }
  return "unknown";
}

IpoptQpResult solveWithIpopt(const QpProblem& problem, const IpoptQpOptions& options) {
  IpoptQpResult result;
  if (!options.isValid(&result.message) || !problem.isValid(&result.message)) return result;
  if (problem.variables() > std::numeric_limits<Index>::max() || problem.A.nonZeros() > std::numeric_limits<Index>::max() ||
      problem.P.nonZeros() > std::numeric_limits<Index>::max()) {
    result.message = "the problem is too large for Ipopt's int indices";
    return result;
  }

  // Both objects are owned by Ipopt's reference-counting SmartPtr and freed when the last
  // pointer goes out of scope (the application also holds the TNLP during the solve), so
  // nothing may delete them by hand; `qp` only looks at the TNLP while `tnlp` keeps it.
  auto* qp = new QpTnlp(problem, result);
  const Ipopt::SmartPtr<Ipopt::TNLP> tnlp = qp;
  if (!qp->conflict().empty()) {
    // Ipopt rejects crossed variable bounds as an invalid problem; they are a proof of
    // infeasibility found before any iteration.
    result.status = IpoptQpStatus::kInfeasible;
    result.message = "presolve: " + qp->conflict();
    return result;
  }
  // First with QpTnlp's scaling, which gives the accurate optimum. On infeasible problems
  // that scaling can leave Ipopt's restoration phase crawling without ever declaring
  // infeasibility, so a run that ends neither optimal nor infeasible gets a second opinion
  // under Ipopt's own gradient-based scaling, which detects those; only its infeasible
  // verdict is taken (its optimum is the less accurate one).
  const IpoptRun first = runIpopt(tnlp, options, "user-scaling");
  result.iterations = first.iterations;
  result.message = returnStatusName(first.status);
  result.status = toStatus(first.status);
  if (result.status != IpoptQpStatus::kOther) return result;
  const IpoptRun second = runIpopt(tnlp, options, "gradient-based");
  result.iterations += second.iterations;
  result.message += fmt::format("; gradient-based scaling: {}", returnStatusName(second.status));
  if (toStatus(second.status) == IpoptQpStatus::kInfeasible) result.status = IpoptQpStatus::kInfeasible;
  return result;
}

}  // namespace quadtrack::test
