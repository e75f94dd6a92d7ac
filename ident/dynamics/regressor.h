#pragma once

#include <Eigen/Core>
#include <vector>

#include "ident/dynamics/chain_motion.h"
#include "ident/model/robot_model.h"

namespace ident {

/// Scratch memory for ComputeRegressor (sized once per model).
class RegressorWorkspace {
 public:
  explicit RegressorWorkspace(const RobotModel& model);
  std::vector<LinkMotion> links;
  // For link i, the motion subspaces (sw, sv) of the joints that carry it
  // (model.support(i), base first) expressed in frame i: 6 components of
  // support(i).size() values each, from axes[axes_start[i]], stored by
  // component so that the work for all joints runs down contiguous memory.
  std::vector<double> axes;
  std::vector<int> axes_start;
};

/// The regressor Y(q, qd, qdd), n x num_parameters(), with
/// \f$ \tau = Y(q,\dot q,\ddot q)\,\pi \f$ for the parameter order of
/// RobotModel::ParameterNames(): 10 inertial parameters per link, then the
/// drive columns joint by joint.
///
/// Joint j feels link i when it carries it (j on model.support(i); in a
/// chain j <= i, so that Y is block upper triangular) through
/// \f$ Y_{ji} = (X_{i\leftarrow j} S_j)^T A_i(v_i, a_i) \f$, one projection of
/// the link's 6x10 Newton-Euler map onto the axis of joint j carried into
/// link frame i. Every entry of Y is written.
/// @param[out] Y preallocated, num_joints() x num_parameters()
/// @pre sizes match (not checked: this is the hot path).
void ComputeRegressor(const RobotModel& model,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      RegressorWorkspace* workspace,
                      Eigen::Ref<Eigen::MatrixXd> Y);

namespace internal {

/// ComputeRegressor into a Y that already holds zeros wherever the
/// regressor is structurally zero (a Y only ever written by this function
/// for this model, zeroed once): the clearing pass over all of Y is
/// skipped, which is a tenth of a Panda regressor's time.
void ComputeRegressorOverZeros(const RobotModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qd,
                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                               RegressorWorkspace* workspace,
                               Eigen::Ref<Eigen::MatrixXd> Y);

}  // namespace internal

/// Checked, allocating form of ComputeRegressor.
/// @throws InputError on wrong sizes or non-finite values.
Eigen::MatrixXd Regressor(const RobotModel& model,
                          const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd,
                          const Eigen::Ref<const Eigen::VectorXd>& qdd);

/// The observation matrix W: the regressors of N states stacked, rows
/// s*n .. s*n+n-1 for state s. States are the rows of Q, Qd, Qdd (N x n).
/// @throws InputError on wrong sizes or non-finite values.
Eigen::MatrixXd ObservationMatrix(const RobotModel& model,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Qd,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Qdd);

/// Same, into preallocated storage W (N n x num_parameters()), so that a
/// block-by-block caller reuses its memory.
void ComputeObservationMatrix(const RobotModel& model,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXd>& Qd,
                              const Eigen::Ref<const Eigen::MatrixXd>& Qdd,
                              RegressorWorkspace* workspace,
                              Eigen::Ref<Eigen::MatrixXd> W);

}  // namespace ident
