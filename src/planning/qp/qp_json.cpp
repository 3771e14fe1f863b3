#include "planning/qp/qp_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/validation.hpp"

namespace quadtrack::planning::qp {
namespace {

// OSQP's stand-in for infinity in l and u.
constexpr double kOsqpInfinity = 1e30;
// Far above the dumps of a replan (a few hundred kB); a guard against reading a wrong file.
constexpr std::size_t kMaxFileBytes = std::size_t{256} << 20;

nlohmann::json cscToJson(Eigen::SparseMatrix<double> matrix) {
  matrix.makeCompressed();
  const Eigen::Index nonzeros = matrix.nonZeros();
  return {{"indptr", std::vector<long>(matrix.outerIndexPtr(), matrix.outerIndexPtr() + matrix.outerSize() + 1)},
          {"indices", std::vector<long>(matrix.innerIndexPtr(), matrix.innerIndexPtr() + nonzeros)},
          {"data", std::vector<double>(matrix.valuePtr(), matrix.valuePtr() + nonzeros)}};
}

std::vector<double> boundsToJson(const Eigen::VectorXd& bounds) {
  std::vector<double> values(bounds.data(), bounds.data() + bounds.size());
  for (double& v : values) v = std::clamp(v, -kOsqpInfinity, kOsqpInfinity);
  return values;
}

// A count (n, m) of at most 2³¹ - 1.
bool readCount(const nlohmann::json& json, const char* key, Eigen::Index* count, std::string* error) {
  if (!json.contains(key)) return common::reportInvalid(error, fmt::format("missing key \"{}\"", key));
  const nlohmann::json& value = json.at(key);
  if (!value.is_number_integer() || value.get<std::int64_t>() < 0 || value.get<std::int64_t>() > INT32_MAX) {
    return common::reportInvalid(error, fmt::format("\"{}\": expected an integer in [0, 2^31), got {}", key, value.dump()));
  }
  *count = value.get<Eigen::Index>();
  return true;
}

// An array of `size` finite numbers.
bool readNumbers(const nlohmann::json& parent, const std::string& key, const std::string& name, Eigen::Index size,
                 std::vector<double>* values, std::string* error) {
  if (!parent.contains(key)) return common::reportInvalid(error, fmt::format("missing key \"{}\"", name));
  const nlohmann::json& array = parent.at(key);
  if (!array.is_array() || static_cast<Eigen::Index>(array.size()) != size) {
    return common::reportInvalid(error, fmt::format("\"{}\": expected an array of {} numbers", name, size));
  }
  values->clear();
  values->reserve(array.size());
  for (std::size_t k = 0; k < array.size(); ++k) {
    if (!array[k].is_number() || !std::isfinite(array[k].get<double>())) {
      return common::reportInvalid(error, fmt::format("\"{}\"[{}]: expected a finite number, got {}", name, k, array[k].dump()));
    }
    values->push_back(array[k].get<double>());
  }
  return true;
}

// An array of `size` integers in [0, limit].
bool readIndices(const nlohmann::json& parent, const std::string& key, const std::string& name, Eigen::Index size,
                 Eigen::Index limit, std::vector<Eigen::Index>* values, std::string* error) {
  if (!parent.contains(key)) return common::reportInvalid(error, fmt::format("missing key \"{}\"", name));
  const nlohmann::json& array = parent.at(key);
  if (!array.is_array() || static_cast<Eigen::Index>(array.size()) != size) {
    return common::reportInvalid(error, fmt::format("\"{}\": expected an array of {} integers", name, size));
  }
  values->clear();
  values->reserve(array.size());
  for (std::size_t k = 0; k < array.size(); ++k) {
    if (!array[k].is_number_integer() || array[k].get<std::int64_t>() < 0 || array[k].get<std::int64_t>() > limit) {
      return common::reportInvalid(error, fmt::format("\"{}\"[{}]: expected an integer in [0, {}], got {}", name, k, limit,
                                                      array[k].dump()));
    }
    values->push_back(array[k].get<Eigen::Index>());
  }
  return true;
}

// A rows × cols matrix in compressed sparse columns; with upper_only, no entry below the
// diagonal (OSQP reads only P's upper triangle, so a lower entry would mean another P).
bool readCsc(const nlohmann::json& json, const char* key, Eigen::Index rows, Eigen::Index cols, bool upper_only,
             Eigen::SparseMatrix<double>* matrix, std::string* error) {
  if (!json.contains(key) || !json.at(key).is_object()) {
    return common::reportInvalid(error, fmt::format("\"{}\": expected an object with indptr, indices and data", key));
  }
  const nlohmann::json& csc = json.at(key);
  const std::string prefix(key);
  std::vector<Eigen::Index> indptr;
  if (!readIndices(csc, "indptr", prefix + ".indptr", cols + 1, INT32_MAX, &indptr, error)) return false;
  const Eigen::Index nonzeros = indptr.back();
  if (indptr.front() != 0) return common::reportInvalid(error, fmt::format("\"{}.indptr\"[0]: expected 0", key));
  for (std::size_t col = 1; col < indptr.size(); ++col) {
    if (indptr[col] < indptr[col - 1]) {
      return common::reportInvalid(error, fmt::format("\"{}.indptr\"[{}]: expected a non-decreasing array", key, col));
    }
  }
  std::vector<Eigen::Index> indices;
  std::vector<double> data;
  if (!readIndices(csc, "indices", prefix + ".indices", nonzeros, std::max<Eigen::Index>(rows - 1, 0), &indices, error) ||
      !readNumbers(csc, "data", prefix + ".data", nonzeros, &data, error)) {
    return false;
  }
  if (nonzeros > 0 && rows == 0) return common::reportInvalid(error, fmt::format("\"{}.indices\": the matrix has no rows", key));
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(nonzeros));
  for (Eigen::Index col = 0; col < cols; ++col) {
    const auto begin = static_cast<std::size_t>(indptr[static_cast<std::size_t>(col)]);
    const auto end = static_cast<std::size_t>(indptr[static_cast<std::size_t>(col) + 1]);
    for (std::size_t k = begin; k < end; ++k) {
      if (k > begin && indices[k] <= indices[k - 1]) {
        return common::reportInvalid(error, fmt::format("\"{}.indices\"[{}]: rows of column {} must increase", key, k, col));
      }
      if (upper_only && indices[k] > col) {
        return common::reportInvalid(error, fmt::format("\"{}\": entry ({}, {}) lies below the diagonal; expected the upper triangle", key, indices[k], col));
      }
      entries.emplace_back(indices[k], col, data[k]);
    }
  }
  matrix->resize(rows, cols);
  matrix->setFromTriplets(entries.begin(), entries.end());
  return true;
}

bool readBounds(const nlohmann::json& json, const char* key, Eigen::Index m, Eigen::VectorXd* bounds, std::string* error) {
  std::vector<double> values;
  if (!readNumbers(json, key, key, m, &values, error)) return false;
  bounds->resize(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double v = values[static_cast<std::size_t>(i)];
    (*bounds)[i] = v >= kOsqpInfinity ? INFINITY : v <= -kOsqpInfinity ? -INFINITY : v;
  }
  return true;
}

}  // namespace

nlohmann::json qpToOsqpJson(const QpProblem& problem) {
  const Eigen::SparseMatrix<double> upper = problem.P.triangularView<Eigen::Upper>();
  return {{"n", problem.variables()},
          {"m", problem.constraints()},
          {"P", cscToJson(upper)},
          {"q", std::vector<double>(problem.q.data(), problem.q.data() + problem.q.size())},
          {"A", cscToJson(problem.A)},
          {"l", boundsToJson(problem.l)},
          {"u", boundsToJson(problem.u)}};
}

bool qpFromOsqpJson(const nlohmann::json& json, QpProblem* problem, std::string* error) {
  if (!json.is_object()) return common::reportInvalid(error, "expected a JSON object with n, m, P, q, A, l and u");
  Eigen::Index n = 0;
  Eigen::Index m = 0;
  if (!readCount(json, "n", &n, error) || !readCount(json, "m", &m, error)) return false;
  QpProblem read;
  std::vector<double> q;
  // The vectors first: their lengths are backed by the file, so a huge n or m in a small
  // file is refused before any matrix of that size is allocated.
  if (!readNumbers(json, "q", "q", n, &q, error) || !readBounds(json, "l", m, &read.l, error) ||
      !readBounds(json, "u", m, &read.u, error) || !readCsc(json, "P", n, n, true, &read.P, error) ||
      !readCsc(json, "A", m, n, false, &read.A, error)) {
    return false;
  }
  read.q = Eigen::Map<const Eigen::VectorXd>(q.data(), n);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (read.l[i] > read.u[i]) {
      return common::reportInvalid(error, fmt::format("\"l\"[{}] = {} exceeds \"u\"[{}] = {}", i, read.l[i], i, read.u[i]));
    }
  }
  if (!read.isValid(error)) return false;
  *problem = std::move(read);
  return true;
}

QpProblem readOsqpJsonFile(const std::string& path) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(common::readFile(path, kMaxFileBytes));
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number beyond a double
    throw common::InputError(fmt::format("{}: not JSON ({})", path, e.what()));
  }
  QpProblem problem;
  std::string error;
  if (!qpFromOsqpJson(json, &problem, &error)) throw common::InputError(fmt::format("{}: {}", path, error));
  return problem;
}

}  // namespace quadtrack::planning::qp
