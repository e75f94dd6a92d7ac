#include "ident/base_parameters.h"

#include <Eigen/QR>
#include <Eigen/SPQRSupport>
#include <Eigen/SVD>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "ident/error.h"
#include "ident/regressor.h"

namespace ident {
namespace {

// Coefficients below this are round-off of exact zeros.
constexpr double kCoefficientZero = 1e-9;

std::string FormatCoefficient(double c) {
  std::ostringstream out;
  out.precision(6);
  out << c;
  return out.str();
}

std::string Combination(const Eigen::RowVectorXd& k,
                        int lead,
                        const std::vector<std::string>& names) {
  std::string s = names[lead];
  for (int j = 0; j < k.size(); ++j) {
    if (j == lead || k(j) == 0.0) continue;
    const double c = k(j);
    s += c < 0 ? " - " : " + ";
    if (std::abs(std::abs(c) - 1.0) > 1e-12) {
      s += FormatCoefficient(std::abs(c)) + "*";
    }
    s += names[j];
  }
  return s;
}

// Rank and span cross-check with SuiteSparseQR on the sparse W (the
// regressor's block triangular zeros make it genuinely sparse).
void CrossCheckWithSpqr(const Eigen::MatrixXd& Ws,
                        const std::vector<int>& independent,
                        double tolerance,
                        BaseParameters* base) {
  const Eigen::SparseMatrix<double> S = Ws.sparseView(0.0, 0.0);
  Eigen::SPQR<Eigen::SparseMatrix<double>> spqr;
  // SPQR treats columns with norm below the threshold as dependent; the
  // columns are unit-scaled, so this is the same relative tolerance.
  spqr.setPivotThreshold(tolerance * std::sqrt(double(Ws.rows())));
  spqr.compute(S);
  base->rank_spqr = spqr.info() == Eigen::Success ? spqr.rank() : -1;
  if (base->rank_spqr < 0) return;
  // Same span: SPQR's leading columns together with ours still have the
  // common rank.
  // colsPermutation() returns a Map by value: keep it alive while its
  // indices are read (ASan found the dangling reference).
  const auto permutation = spqr.colsPermutation();
  const auto& perm = permutation.indices();
  Eigen::MatrixXd both(Ws.rows(), independent.size() + base->rank_spqr);
  for (size_t k = 0; k < independent.size(); ++k) {
    both.col(k) = Ws.col(independent[k]);
  }
  for (int k = 0; k < base->rank_spqr; ++k) {
    both.col(independent.size() + k) = Ws.col(perm(k));
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(both);
  qr.setThreshold(tolerance);
  base->spqr_same_span =
      qr.rank() == base->rank && base->rank_spqr == base->rank;
}

}  // namespace

void RandomStates(const RobotModel& model,
                  int num_states,
                  std::uint32_t seed,
                  Eigen::MatrixXd* Q,
                  Eigen::MatrixXd* Qd,
                  Eigen::MatrixXd* Qdd) {
  const int n = model.num_joints();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Q->resize(num_states, n);
  Qd->resize(num_states, n);
  Qdd->resize(num_states, n);
  for (int s = 0; s < num_states; ++s) {
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.joint(i).limits;
      (*Q)(s, i) =
          std::uniform_real_distribution<double>(l.q_min, l.q_max)(rng);
      (*Qd)(s, i) = normal(rng);
      (*Qdd)(s, i) = normal(rng);
    }
  }
}

BaseParameters BaseParametersFromObservations(
    const Eigen::Ref<const Eigen::MatrixXd>& W,
    const std::vector<std::string>& standard_names,
    double tolerance,
    const std::vector<int>& preference) {
  const int P = static_cast<int>(W.cols());
  IDENT_DEMAND(static_cast<int>(standard_names.size()) == P);
  BaseParameters base;
  base.num_standard_parameters = P;
  base.standard_names = standard_names;

  // Unit-scale the non-zero columns so that the tolerance is relative.
  Eigen::MatrixXd Ws = W;
  const double largest = W.colwise().norm().maxCoeff();
  for (int j = 0; j < P; ++j) {
    const double norm = Ws.col(j).norm();
    if (norm > kCoefficientZero * largest) {
      Ws.col(j) /= norm;
    } else {
      Ws.col(j).setZero();
    }
  }

  // Greedy selection in order of preference: keep a column when it is not
  // in the span of those kept so far (Gram-Schmidt, orthogonalised twice).
  std::vector<int> order = preference;
  if (order.empty()) {
    for (int j = 0; j < P; ++j) order.push_back(j);
  }
  IDENT_DEMAND(static_cast<int>(order.size()) == P);
  Eigen::MatrixXd Q(Ws.rows(), P);
  for (const int j : order) {
    Eigen::VectorXd r = Ws.col(j);
    if (r.squaredNorm() == 0.0) continue;
    const int k = static_cast<int>(base.independent.size());
    for (int pass = 0; pass < 2; ++pass) {
      r -= Q.leftCols(k) * (Q.leftCols(k).transpose() * r);
    }
    const double distance = r.norm();
    if (distance > tolerance) {
      Q.col(k) = r / distance;
      base.independent.push_back(j);
    }
  }
  base.rank = static_cast<int>(base.independent.size());
  std::sort(base.independent.begin(), base.independent.end());

  // K = [1 Gamma] with W_dependent = W_b Gamma (least squares, exact here).
  Eigen::MatrixXd Wb(W.rows(), base.rank);
  for (int k = 0; k < base.rank; ++k) Wb.col(k) = W.col(base.independent[k]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_b(Wb);
  base.K = Eigen::MatrixXd::Zero(base.rank, P);
  std::vector<bool> is_independent(P, false);
  for (int k = 0; k < base.rank; ++k) {
    base.K(k, base.independent[k]) = 1.0;
    is_independent[base.independent[k]] = true;
  }
  for (int j = 0; j < P; ++j) {
    if (is_independent[j] || Ws.col(j).squaredNorm() == 0.0) continue;
    Eigen::VectorXd gamma = qr_b.solve(W.col(j));
    for (int k = 0; k < base.rank; ++k) {
      if (std::abs(gamma(k)) < kCoefficientZero) gamma(k) = 0.0;
      // The coefficients are geometric constants (a, d, a^2, ...): drop the
      // round-off of the least-squares solve beyond 12 digits.
      base.K(k, j) =
          std::stod(internal::StrCat(std::setprecision(12), gamma(k)));
    }
  }

  for (int k = 0; k < base.rank; ++k) {
    base.combinations.push_back(
        Combination(base.K.row(k), base.independent[k], standard_names));
  }
  base.identifiability.resize(P);
  for (int j = 0; j < P; ++j) {
    const int uses = static_cast<int>((base.K.col(j).array() != 0.0).count());
    if (uses == 0) {
      base.identifiability[j] = Identifiability::kUnidentifiable;
    } else if (uses == 1 && is_independent[j]) {
      const int k = static_cast<int>(
          std::find(base.independent.begin(), base.independent.end(), j) -
          base.independent.begin());
      const int terms =
          static_cast<int>((base.K.row(k).array() != 0.0).count());
      base.identifiability[j] = terms == 1 ? Identifiability::kAlone
                                           : Identifiability::kInCombination;
    } else {
      base.identifiability[j] = Identifiability::kInCombination;
    }
  }

  // Cross-checks: SVD (the gap), pivoted QR and SuiteSparseQR ranks.
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(Ws);
  const Eigen::VectorXd sv = svd.singularValues();
  base.singular_values = sv / sv(0);
  if (base.rank > 0) {
    base.smallest_kept_singular_value = base.singular_values(base.rank - 1);
  }
  if (base.rank < sv.size()) {
    base.largest_dropped_singular_value = base.singular_values(base.rank);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ws);
  qr.setThreshold(tolerance);
  base.rank_pivoted_qr = static_cast<int>(qr.rank());
  CrossCheckWithSpqr(Ws, base.independent, tolerance, &base);
  return base;
}

std::vector<int> PreferredParameterOrder(const RobotModel& model) {
  // Inertias and first moments lead; masses, Iyy and mz (the parameters the
  // classical regrouping rules eliminate) come after all of them, and the
  // drive columns last, so that what can be regrouped is regrouped into
  // the link terms (Izz1 + Ia1, Izz1 + a^2 m2, mx1 + a m2).
  const int n = model.num_joints();
  std::vector<int> order;
  for (const int k : {9, 4, 5, 7, 8, 1, 2}) {  // Izz Ixx Ixy Ixz Iyz mx my
    for (int i = 0; i < n; ++i) order.push_back(10 * i + k);
  }
  for (const int k : {6, 3, 0}) {  // Iyy mz m
    for (int i = 0; i < n; ++i) order.push_back(10 * i + k);
  }
  for (int j = 10 * n; j < model.num_parameters(); ++j) order.push_back(j);
  return order;
}

BaseParameters ComputeBaseParameters(const RobotModel& model,
                                     const BaseParametersOptions& options) {
  const int n = model.num_joints();
  const int num_states = options.num_states > 0
                             ? options.num_states
                             : std::max(200, 4 * model.num_parameters() / n);
  Eigen::MatrixXd Q, Qd, Qdd;
  RandomStates(model, num_states, options.seed, &Q, &Qd, &Qdd);
  const Eigen::MatrixXd W = ObservationMatrix(model, Q, Qd, Qdd);
  return BaseParametersFromObservations(W,
                                        model.ParameterNames(),
                                        options.tolerance,
                                        PreferredParameterOrder(model));
}

Eigen::MatrixXd BaseRegressor(const BaseParameters& base,
                              const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  Eigen::MatrixXd Yb(Y.rows(), base.rank);
  for (int k = 0; k < base.rank; ++k) Yb.col(k) = Y.col(base.independent[k]);
  return Yb;
}

}  // namespace ident
