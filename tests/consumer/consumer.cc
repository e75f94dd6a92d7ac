// Uses the installed library as a controller or simulator project would:
// loads a model, checks Y(q, qd, qdd) * theta against the inverse dynamics
// at a few states, and prints the number of base parameters.
#include <cstdio>
#include <exception>
#include <random>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/regressor.h"
#include "ident/estimation/base_parameters.h"
#include "ident/model/model_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer MODEL.yaml\n");
    return 2;
  }
  try {
    const ident::RobotModel model = ident::LoadRobotModel(argv[1]);
    const ident::DynamicParameters& theta = *model.parameters();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const int n = model.num_joints();
    double worst = 0.0;
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd q(n), qd(n), qdd(n);
      for (int i = 0; i < n; ++i) {
        q(i) = uniform(rng);
        qd(i) = uniform(rng);
        qdd(i) = uniform(rng);
      }
      const Eigen::VectorXd tau = ident::InverseDynamics(model, theta, q, qd, qdd);
      const Eigen::VectorXd Y_theta =
          ident::Regressor(model, q, qd, qdd) * model.ToVector(theta);
      worst = std::max(worst, (Y_theta - tau).norm() / tau.norm());
    }
    const ident::BaseParameters base = ident::ComputeBaseParameters(model);
    std::printf("%s: %d base parameters of %d, |Y theta - tau| / |tau| <= %.1e\n",
                model.name().c_str(), base.rank, base.num_standard_parameters,
                worst);
    return worst < 1e-10 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
