#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident {

struct BaseParametersOptions {
  /// Random states stacked into the observation matrix; 0 picks
  /// max(200, 4 * num_parameters / num_joints).
  int num_states = 0;
  std::uint32_t seed = 42;
  /// A column is independent when its distance to the span of the columns
  /// before it exceeds `tolerance` times its norm (both unit-scaled), and the
  /// rank counts the singular values of the column-scaled observation matrix
  /// above `tolerance` times the largest. Dependent columns sit at ~1e-13,
  /// independent ones above ~1e-5 on every shipped model (see
  /// base_parameters_test.cc), so 1e-8 lies in the gap.
  double tolerance = 1e-8;
};

/// How a standard parameter enters the base parameters.
enum class Identifiability {
  kAlone,           // a base parameter by itself, in no other combination
  kInCombination,   // only inside combinations with others
  kUnidentifiable,  // has no effect on the torques
};

/// The identifiable (base) parameters: beta = K pi and Y pi = Y_b beta for
/// every state, with Y_b the columns `independent` of Y.
struct BaseParameters {
  int rank = 0;
  int num_standard_parameters = 0;
  /// Standard parameter index that leads each base parameter (size rank),
  /// increasing; Y_b = Y(:, independent).
  std::vector<int> independent;
  /// rank x num_standard_parameters: beta_k = sum_j K(k, j) pi_j, with
  /// K(k, independent[k]) = 1.
  Eigen::MatrixXd K;
  std::vector<std::string> standard_names;
  /// e.g. "Izz1 + 0.04*m2 + 0.2*mx2", per base parameter.
  std::vector<std::string> combinations;
  std::vector<Identifiability> identifiability;  // per standard parameter
  /// Of the column-scaled observation matrix, descending.
  Eigen::VectorXd singular_values;
  /// Largest and smallest kept relative singular value, and the largest
  /// dropped one (0 when the matrix has full column rank).
  double smallest_kept_singular_value = 0.0;
  double largest_dropped_singular_value = 0.0;
  /// Above 800 standard parameters the SVD is skipped: the two figures
  /// above are then the greedy selection's smallest kept and largest
  /// dropped distance to the span (column-scaled), and the pivoted-QR and
  /// SuiteSparseQR ranks are -1 (not computed).
  bool gap_from_distances = false;
  /// Rank of the same matrix by Eigen's column-pivoting QR and by
  /// SuiteSparseQR, and whether SuiteSparseQR's columns span the same space.
  int rank_pivoted_qr = 0;
  int rank_spqr = 0;
  bool spqr_same_span = false;
};

/// Finds the base parameters of a model from its regressor stacked over
/// random states (seeded): a rank-revealing greedy QR in the order of
/// PreferredParameterOrder, so that masses and rotor inertias are regrouped
/// into link inertias and first moments, cross-checked by pivoted QR, SVD
/// and SuiteSparseQR.
BaseParameters ComputeBaseParameters(const RobotModel& model,
                                     const BaseParametersOptions& options = {});

/// Same, from a given observation matrix W (rows: stacked joint torques),
/// choosing the leading columns greedily in the order `preference` (empty:
/// column order).
BaseParameters BaseParametersFromObservations(
    const Eigen::Ref<const Eigen::MatrixXd>& W,
    const std::vector<std::string>& standard_names,
    double tolerance,
    const std::vector<int>& preference = {});

/// The order in which ComputeBaseParameters prefers parameters to lead a
/// base parameter.
std::vector<int> PreferredParameterOrder(const RobotModel& model);

/// Y_b: the columns of Y (or W) that lead the base parameters.
Eigen::MatrixXd BaseRegressor(const BaseParameters& base,
                              const Eigen::Ref<const Eigen::MatrixXd>& Y);

/// Random states within the joint limits (q uniform, qd and qdd normal with
/// unit scale), rows of the three returned matrices.
void RandomStates(const RobotModel& model,
                  int num_states,
                  std::uint32_t seed,
                  Eigen::MatrixXd* Q,
                  Eigen::MatrixXd* Qd,
                  Eigen::MatrixXd* Qdd);

}  // namespace ident
