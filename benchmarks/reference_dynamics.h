#pragma once

// A frozen copy of the regressor and inverse dynamics as they stood on
// 2026-12-17 (commit 7bff3ff), kept so that dynamics_benchmark times the
// library against it in the same run (issue 19). Not used by the library;
// do not optimise it.

#include <Eigen/Core>
#include <vector>

#include "ident/model/robot_model.h"

namespace ident::reference {

struct LinkMotion {
  Eigen::Matrix3d E;
  Eigen::Vector3d r, w, v, dw, dv;
};

struct Workspace {
  explicit Workspace(const RobotModel& model)
      : links(model.num_joints()),
        axes(model.num_joints(), 6),
        f(model.num_joints()),
        n(model.num_joints()) {}
  std::vector<LinkMotion> links;
  Eigen::Matrix<double, Eigen::Dynamic, 6> axes;
  std::vector<Eigen::Vector3d> f, n;
};

void ComputeRegressor(const RobotModel& model,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      Workspace* workspace,
                      Eigen::Ref<Eigen::MatrixXd> Y);

void InverseDynamics(const RobotModel& model,
                     const DynamicParameters& params,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     Workspace* workspace,
                     Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace ident::reference
