#include "ident/estimation/base_parameters.h"

#include <Eigen/QR>
#include <Eigen/SPQRSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <functional>
#include <future>
#include <iomanip>
#include <random>
#include <sstream>

#include "ident/dynamics/regressor.h"
#include "ident/support/error.h"
#include "ident/support/internal/dense_svd.h"

namespace ident {
namespace {

// Coefficients below this are round-off of exact zeros.
constexpr double kCoefficientZero = 1e-9;
// Above this many standard parameters (about 60 joints) the pivoted-QR and
// SuiteSparseQR cross-checks of the rank are skipped (reported as -1).
constexpr int kMaxCrossCheckedParameters = 800;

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

// SuiteSparseQR's rank of the sparse Ws (the regressor's block triangular
// zeros make it genuinely sparse) and the columns it leads with: the
// cross-check of our rank and span. It takes longer than the rest of
// BaseParametersFromObservations together, so it runs on a thread of its
// own meanwhile.
struct SpqrColumns {
  int rank = -1;  // -1 when SPQR failed
  std::vector<int> leading;
};

SpqrColumns SpqrRankAndColumns(const Eigen::MatrixXd& Ws, double tolerance) {
  // In SPQR's own index type: no conversion inside it.
  using Sparse =
      Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;
  const Sparse S = Ws.sparseView(0.0, 0.0);
  Eigen::SPQR<Sparse> spqr;
  // SPQR treats columns with norm below the threshold as dependent; the
  // columns are unit-scaled, so this is the same relative tolerance.
  spqr.setPivotThreshold(tolerance * std::sqrt(double(Ws.rows())));
  spqr.compute(S);
  SpqrColumns columns;
  if (spqr.info() != Eigen::Success) return columns;
  columns.rank = static_cast<int>(spqr.rank());
  // colsPermutation() returns a Map by value: keep it alive while its
  // indices are read (ASan found the dangling reference).
  const auto permutation = spqr.colsPermutation();
  const auto& perm = permutation.indices();
  for (int k = 0; k < columns.rank; ++k) {
    columns.leading.push_back(static_cast<int>(perm(k)));
  }
  return columns;
}

// Same span: SPQR's leading columns together with ours still have the
// common rank. Compared on R, the triangular factor of Ws's columns in
// the order `position` gives (Ws.col(j) = Q R.col(position[j]) with Q's
// columns orthonormal: the same ranks at P rows instead of W's).
void CrossCheckWithSpqr(const SpqrColumns& spqr,
                        const Eigen::MatrixXd& R,
                        const std::vector<int>& position,
                        const std::vector<int>& independent,
                        double tolerance,
                        BaseParameters* base) {
  base->rank_spqr = spqr.rank;
  if (spqr.rank < 0) return;
  Eigen::MatrixXd both(R.rows(), independent.size() + spqr.leading.size());
  for (size_t k = 0; k < independent.size(); ++k) {
    both.col(k) = R.col(position[independent[k]]);
  }
  for (size_t k = 0; k < spqr.leading.size(); ++k) {
    both.col(independent.size() + k) = R.col(position[spqr.leading[k]]);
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
  const Eigen::RowVectorXd column_norm = W.colwise().norm();
  const double largest = column_norm.maxCoeff();
  for (int j = 0; j < P; ++j) {
    if (column_norm(j) > kCoefficientZero * largest) {
      Ws.col(j) /= column_norm(j);
    } else {
      Ws.col(j).setZero();
    }
  }

  std::future<SpqrColumns> spqr;
  if (P <= kMaxCrossCheckedParameters) {
    spqr = std::async(std::launch::async, SpqrRankAndColumns, std::cref(Ws),
                      tolerance);
  }

  // Greedy selection in order of preference: keep a column when its
  // distance to the span of the columns before it exceeds the tolerance.
  // Unpivoted Householder QR of the columns in that order gives exactly
  // these distances as |R(k, k)| (dependent columns add nothing to the
  // span), blocked, so that long chains stay fast.
  std::vector<int> order = preference;
  if (order.empty()) {
    for (int j = 0; j < P; ++j) order.push_back(j);
  }
  IDENT_DEMAND(static_cast<int>(order.size()) == P);
  // Zero rows (when W is wide) change no distance and give R its P rows.
  Eigen::MatrixXd ordered =
      Eigen::MatrixXd::Zero(std::max<Eigen::Index>(Ws.rows(), P), P);
  for (int k = 0; k < P; ++k) {
    ordered.col(k).head(Ws.rows()) = Ws.col(order[k]);
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> greedy(ordered);
  const Eigen::MatrixXd R =
      greedy.matrixQR().topRows(P).triangularView<Eigen::Upper>();
  ordered.resize(0, 0);
  for (int k = 0; k < P; ++k) {
    if (Ws.col(order[k]).squaredNorm() == 0.0) continue;
    if (std::abs(R(k, k)) > tolerance) base.independent.push_back(order[k]);
  }
  base.rank = static_cast<int>(base.independent.size());
  std::sort(base.independent.begin(), base.independent.end());

  // K = [1 Gamma] with W_dependent = W_b Gamma (least squares, exact here),
  // solved on R: with Ws (in preference order) = Q R and Q orthogonal,
  // |Ws_I G - Ws_D| = |R_I G - R_D|, a problem of P rows instead of
  // W's. Then Gamma = S_I^-1 G S_D for the column norms S.
  std::vector<int> position(P);  // of each standard column in `order`
  for (int k = 0; k < P; ++k) position[order[k]] = k;
  base.K = Eigen::MatrixXd::Zero(base.rank, P);
  std::vector<bool> is_independent(P, false);
  Eigen::MatrixXd R_I(P, base.rank);
  for (int k = 0; k < base.rank; ++k) {
    base.K(k, base.independent[k]) = 1.0;
    is_independent[base.independent[k]] = true;
    R_I.col(k) = R.col(position[base.independent[k]]);
  }
  std::vector<int> dependent;
  for (int j = 0; j < P; ++j) {
    if (!is_independent[j] && Ws.col(j).squaredNorm() != 0.0) {
      dependent.push_back(j);
    }
  }
  Eigen::MatrixXd R_D(P, dependent.size());
  for (size_t d = 0; d < dependent.size(); ++d) {
    R_D.col(d) = R.col(position[dependent[d]]);
  }
  const Eigen::MatrixXd G = Eigen::HouseholderQR<Eigen::MatrixXd>(R_I).solve(R_D);
  for (size_t d = 0; d < dependent.size(); ++d) {
    const int j = dependent[d];
    for (int k = 0; k < base.rank; ++k) {
      const int i = base.independent[k];
      double gamma = G(k, d) * column_norm(j) / column_norm(i);
      if (std::abs(gamma) < kCoefficientZero) gamma = 0.0;
      // The coefficients are geometric constants (a, d, a^2, ...): drop the
      // round-off of the least-squares solve beyond 12 digits.
      base.K(k, j) =
          gamma == 0.0
              ? 0.0
              : std::stod(internal::StrCat(std::setprecision(12), gamma));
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

  // Cross-checks: SVD (the gap), pivoted QR and SuiteSparseQR ranks. R has
  // the singular values and rank of Ws (Q is orthogonal) at P x P.
  if (P <= kMaxCrossCheckedParameters) {
    const Eigen::VectorXd sv = SingularValues(R);
    base.singular_values = sv / sv(0);
    if (base.rank > 0) {
      base.smallest_kept_singular_value = base.singular_values(base.rank - 1);
    }
    if (base.rank < sv.size()) {
      base.largest_dropped_singular_value = base.singular_values(base.rank);
    }
  } else {
    // Past the cross-check size, the gap of the greedy decision itself:
    // the distances |R(k, k)| of the kept and the dropped columns.
    base.gap_from_distances = true;
    base.smallest_kept_singular_value = 1.0;
    for (int k = 0; k < P; ++k) {
      const double distance = std::abs(R(k, k));
      if (Ws.col(order[k]).squaredNorm() == 0.0) continue;
      if (is_independent[order[k]]) {
        base.smallest_kept_singular_value =
            std::min(base.smallest_kept_singular_value, distance);
      } else {
        base.largest_dropped_singular_value =
            std::max(base.largest_dropped_singular_value, distance);
      }
    }
  }
  // The pivoted QRs are unblocked: past this size they would take longer
  // than everything else together, and they only confirm the rank.
  if (P <= kMaxCrossCheckedParameters) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(R);
    qr.setThreshold(tolerance);
    base.rank_pivoted_qr = static_cast<int>(qr.rank());
    CrossCheckWithSpqr(spqr.get(), R, position, base.independent, tolerance,
                       &base);
  } else {
    base.rank_pivoted_qr = base.rank_spqr = -1;
  }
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
  // Enough rows for the rank: 200 states up to 20 joints (every shipped
  // model), and 2 rows per column beyond: a long chain needs far fewer
  // states than 200 for its n equations each.
  const int P = model.num_parameters();
  const int num_states =
      options.num_states > 0
          ? options.num_states
          : std::max((2 * P + n - 1) / n, 200 * n <= 4000 ? 200 : 0);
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
