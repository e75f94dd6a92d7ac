#include "reports/robot_inspection.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ident/dynamics/chain_motion.h"
#include "ident/dynamics/dynamic_bounds.h"
#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "ident/model/dh.h"
#include "ident/support/error.h"
#include "ident/support/internal/dense_svd.h"

namespace ident {
namespace {

// Below this smallest singular value of J [m or rad per unit q] the state
// is reported as singular.
constexpr double kSingularValueThreshold = 1e-6;
// Random configurations over the joint limits for the bounds of M, G, V.
constexpr int kBoundSamples = 2000;

nlohmann::json EulerJson(const EulerAngles& e) {
  return {{"angles", ToJson(Eigen::VectorXd(e.angles))},
          {"singular", e.singular}};
}

std::string FormatMatrix(const nlohmann::json& M, const std::string& indent) {
  std::ostringstream out;
  for (const auto& row : M) {
    out << indent << "[";
    if (row.is_array()) {
      for (size_t j = 0; j < row.size(); ++j) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%11.5g", row[j].get<double>());
        out << buf << (j + 1 < row.size() ? " " : "");
      }
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%11.5g", row.get<double>());
      out << buf;
    }
    out << " ]\n";
  }
  return out.str();
}

std::string FormatVector(const nlohmann::json& v) {
  std::ostringstream out;
  out << "[";
  for (size_t j = 0; j < v.size(); ++j) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v[j].get<double>());
    out << buf << (j + 1 < v.size() ? ", " : "");
  }
  out << "]";
  return out.str();
}

}  // namespace

nlohmann::json ToJson(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json ToJson(const Eigen::VectorXd& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

namespace {

// The URDF chain a model was read as: from which link to which, through
// which joints.
nlohmann::json ChainJson(const RobotModel& model) {
  nlohmann::json joints = nlohmann::json::array();
  for (const Joint& j : model.joints()) joints.push_back(j.name);
  nlohmann::json held = nlohmann::json::object();
  for (const auto& [name, q] : model.held_joints()) held[name] = q;
  nlohmann::json out = {{"root", model.root_link()},
                        {"tip", model.tip_link()},
                        {"joints", joints},
                        {"held", held}};
  if (!model.is_chain()) {
    // What each joint hangs from: "base" or a joint's name.
    nlohmann::json parents = nlohmann::json::array();
    for (int i = 0; i < model.num_joints(); ++i) {
      const int p = model.parent(i);
      parents.push_back(p < 0 ? "base" : model.joint(p).name);
    }
    out["parents"] = parents;
  }
  return out;
}

std::string ChainLine(const nlohmann::json& r) {
  if (!r.contains("chain")) return "";
  const nlohmann::json& chain = r["chain"];
  const bool tree = chain.contains("parents");
  std::string joints;
  for (size_t k = 0; k < chain["joints"].size(); ++k) {
    joints += (joints.empty() ? "" : ", ") +
              (tree ? std::to_string(k + 1) + " " : "") +
              chain["joints"][k].get<std::string>();
    if (tree) joints += " on " + chain["parents"][k].get<std::string>();
  }
  std::string held;
  for (const auto& [name, q] : r["chain"]["held"].items()) {
    held += (held.empty() ? "" : ", ") + name + " = " +
            internal::StrCat(q.get<double>());
  }
  const std::string shape =
      tree ? "tree below " + chain["root"].get<std::string>() +
                 " (--root, --joints): "
           : "chain " + chain["root"].get<std::string>() + " -> " +
                 chain["tip"].get<std::string>() + " (--root, --tip): ";
  return shape + joints + "\n" +
         (held.empty() ? "" : std::string(tree ? "held" : "held off the chain") + " (--hold joint=value): " +
                                  held + "\n");
}

}  // namespace

nlohmann::json InspectRobot(const RobotModel& model, const RobotState& s) {
  CheckState(model, s.q, s.qd, s.qdd);
  const int n = model.num_joints();
  nlohmann::json r;
  r["model"] = model.name();
  r["model_format"] = !model.mjcf().empty()   ? "MJCF"
                      : !model.urdf().empty() ? "URDF"
                                              : "DH";
  r["num_joints"] = n;
  if (!model.root_link().empty()) r["chain"] = ChainJson(model);
  r["state"] = {
      {"q", ToJson(s.q)}, {"qd", ToJson(s.qd)}, {"qdd", ToJson(s.qdd)}};

  nlohmann::json dh = nlohmann::json::array();
  for (const Joint& j : model.joints()) {
    nlohmann::json row = {
        {"name", j.name},
        {"type", j.type == JointType::kRevolute ? "revolute" : "prismatic"}};
    if (j.dh) {
      row["a"] = j.dh->a;
      row["alpha"] = j.dh->alpha;
      row["d"] = j.dh->d;
      row["theta"] = j.dh->theta;
    }
    dh.push_back(row);
  }
  r["dh"] = dh;
  r["dh_convention"] = !model.dh()                              ? "none"
                       : *model.dh() == DhConvention::kStandard ? "standard"
                                                                : "modified";

  const ForwardKinematicsResult fk = ForwardKinematics(model, s.q);
  nlohmann::json transforms = nlohmann::json::array();
  for (const auto& X : fk.joint_transforms) {
    transforms.push_back(ToJson(Eigen::MatrixXd(X.matrix())));
  }
  r["transforms"] = transforms;
  r["T"] = ToJson(Eigen::MatrixXd(fk.end_effector.matrix()));
  const Eigen::Matrix3d R = fk.end_effector.linear();
  r["position"] = ToJson(Eigen::VectorXd(fk.end_effector.translation()));
  r["zyz"] = EulerJson(ZyzFromRotation(R));
  r["rpy"] = EulerJson(RpyFromRotation(R));

  const Eigen::MatrixXd J =
      LinkJacobian(fk, model, n - 1, fk.end_effector.translation());
  r["jacobian"] = ToJson(J);
  for (const auto& [key, convention] :
       {std::pair{"analytic_jacobian_zyz", EulerConvention::kZyz},
        std::pair{"analytic_jacobian_rpy", EulerConvention::kRpy}}) {
    const AnalyticJacobianResult a = AnalyticJacobian(model, s.q, convention);
    r[key] = a.valid ? ToJson(a.J_A) : nlohmann::json(nullptr);
  }
  // Singularity is judged on the task-space Jacobian (for a planar arm the
  // lecture's 2x2 or 3x3 one), where it means det J = 0 or rank loss.
  const TaskJacobian task = TaskSpaceJacobian(model, fk, J);
  r["task_space"] = task.space;
  r["task_jacobian"] = ToJson(task.J);
  if (task.J.rows() == task.J.cols()) r["det_J"] = task.J.determinant();
  const Eigen::VectorXd sv = SingularValues(task.J);
  r["singular_values"] = ToJson(sv);
  // Rank below min(rows, n): with fewer joints than task rows that is the
  // only rank the chain could have.
  r["singular"] = sv(sv.size() - 1) < kSingularValueThreshold;

  if (!model.parameters()) {
    r["dynamics"] =
        "the model has no parameters: add 'parameters:' for M, C, G";
    return r;
  }
  const DynamicParameters& p = *model.parameters();
  const Eigen::MatrixXd M = MassMatrix(model, p, s.q);
  const Eigen::MatrixXd C = CoriolisMatrix(model, p, s.q, s.qd);
  const Eigen::VectorXd G = GravityTorque(model, p, s.q);
  const Eigen::VectorXd F = FrictionTorque(model, p, s.qd);
  const Eigen::VectorXd tau = InverseDynamics(model, p, s.q, s.qd, s.qdd);
  r["M"] = ToJson(M);
  r["C"] = ToJson(C);
  r["G"] = ToJson(G);
  r["friction"] = ToJson(F);
  r["tau"] = ToJson(tau);
  r["qdd"] = ToJson(ForwardDynamics(model, p, s.q, s.qd, tau));

  // The matrix properties of the lecture, evaluated at this state.
  const std::vector<Eigen::MatrixXd> dM = MassMatrixDerivatives(model, p, s.q);
  Eigen::MatrixXd M_dot = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) M_dot += dM[k] * s.qd(k);
  const Eigen::MatrixXd N = M_dot - 2.0 * C;
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues();
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  r["checks"] = {
      {"M_symmetry_error", (M - M.transpose()).cwiseAbs().maxCoeff()},
      {"M_min_eigenvalue", eig.minCoeff()},
      {"M_max_eigenvalue", eig.maxCoeff()},
      {"M_positive_definite", eig.minCoeff() > 0.0},
      {"Mdot_minus_2C_skew_error", (N + N.transpose()).cwiseAbs().maxCoeff()},
      {"equation_residual",
       (M * s.qdd + C * s.qd + F + G - tau).cwiseAbs().maxCoeff() / scale}};
  const DynamicBounds b = EstimateDynamicBounds(model, p, kBoundSamples, 1);
  r["bounds"] = {{"mu1", b.mu1},
                 {"mu2", b.mu2},
                 {"g_b", b.g_b},
                 {"v_b", b.v_b},
                 {"samples", b.num_samples}};
  return r;
}

std::string FormatRobotInspection(const nlohmann::json& r) {
  std::ostringstream out;
  out << "model " << r["model"].get<std::string>() << ": "
      << r["num_joints"].get<int>() << " joints, DH "
      << r["dh_convention"].get<std::string>() << "\n"
      << ChainLine(r);
  out << "state q = " << FormatVector(r["state"]["q"])
      << "  qd = " << FormatVector(r["state"]["qd"])
      << "  qdd = " << FormatVector(r["state"]["qdd"]) << "\n\n";
  out << "DH table\n";
  out << "  joint       type          a      alpha          d      theta\n";
  for (const auto& row : r["dh"]) {
    char buf[160];
    if (row.contains("a")) {
      std::snprintf(buf,
                    sizeof buf,
                    "  %-10s  %-9s %10.5g %10.5g %10.5g %10.5g\n",
                    row["name"].get<std::string>().c_str(),
                    row["type"].get<std::string>().c_str(),
                    row["a"].get<double>(),
                    row["alpha"].get<double>(),
                    row["d"].get<double>(),
                    row["theta"].get<double>());
    } else {
      std::snprintf(buf,
                    sizeof buf,
                    "  %-10s  %-9s (from %s)\n",
                    row["name"].get<std::string>().c_str(),
                    row["type"].get<std::string>().c_str(),
                    r.value("model_format", "URDF").c_str());
    }
    out << buf;
  }
  out << "\n";
  for (size_t i = 0; i < r["transforms"].size(); ++i) {
    out << "H_" << i << "^" << i + 1 << "\n"
        << FormatMatrix(r["transforms"][i], "  ");
  }
  out << "T_0^" << r["num_joints"].get<int>() << " (end effector)\n"
      << FormatMatrix(r["T"], "  ");
  out << "position " << FormatVector(r["position"]) << "\n";
  out << "ZYZ " << FormatVector(r["zyz"]["angles"])
      << (r["zyz"]["singular"].get<bool>() ? "  (singular: theta = 0 or pi)"
                                           : "")
      << "\n";
  out << "RPY " << FormatVector(r["rpy"]["angles"])
      << (r["rpy"]["singular"].get<bool>() ? "  (singular: pitch = +-pi/2)"
                                           : "")
      << "\n\n";
  out << "geometric Jacobian J = [J_v; J_w]\n"
      << FormatMatrix(r["jacobian"], "  ");
  for (const char* key : {"analytic_jacobian_zyz", "analytic_jacobian_rpy"}) {
    out << key << "\n";
    if (r[key].is_null()) {
      out << "  undefined: the Euler angles are at a representation "
             "singularity\n";
    } else {
      out << FormatMatrix(r[key], "  ");
    }
  }
  out << "task-space Jacobian, " << r["task_space"].get<std::string>() << "\n"
      << FormatMatrix(r["task_jacobian"], "  ");
  if (r.contains("det_J")) {
    out << "det J = " << r["det_J"].get<double>() << "\n";
  }
  out << "singular values of the task Jacobian "
      << FormatVector(r["singular_values"])
      << (r["singular"].get<bool>() ? "  -> SINGULAR configuration"
                                    : "  -> not singular")
      << "\n\n";
  if (!r.contains("M")) {
    out << r["dynamics"].get<std::string>() << "\n";
    return out.str();
  }
  out << "dynamics: M(q) qdd + C(q,qd) qd + F(qd) + G(q) = tau\n";
  out << "M(q)\n" << FormatMatrix(r["M"], "  ");
  out << "C(q, qd)\n" << FormatMatrix(r["C"], "  ");
  out << "G(q) = " << FormatVector(r["G"]) << "\n";
  out << "F(qd) = " << FormatVector(r["friction"]) << "\n";
  out << "tau (inverse dynamics) = " << FormatVector(r["tau"]) << "\n";
  out << "qdd (forward dynamics of that tau) = " << FormatVector(r["qdd"])
      << "\n\n";
  const auto& c = r["checks"];
  out << "checks: M symmetric to " << c["M_symmetry_error"].get<double>()
      << ", eigenvalues in [" << c["M_min_eigenvalue"].get<double>() << ", "
      << c["M_max_eigenvalue"].get<double>() << "] ("
      << (c["M_positive_definite"].get<bool>() ? "positive definite"
                                               : "NOT positive definite")
      << "), Mdot - 2C skew to " << c["Mdot_minus_2C_skew_error"].get<double>()
      << ", equation residual " << c["equation_residual"].get<double>() << "\n";
  const auto& b = r["bounds"];
  out << "bounds over the joint limits (" << b["samples"].get<int>()
      << " samples): mu1 = " << b["mu1"].get<double>()
      << ", mu2 = " << b["mu2"].get<double>()
      << " (mu1 I <= M <= mu2 I), |G| <= g_b = " << b["g_b"].get<double>()
      << ", |C qd| <= v_b |qd|^2 with v_b = " << b["v_b"].get<double>() << "\n";
  return out.str();
}

nlohmann::json DescribeBaseParameters(const RobotModel& model,
                                      const BaseParameters& base) {
  nlohmann::json r;
  r["model"] = model.name();
  if (!model.root_link().empty()) r["chain"] = ChainJson(model);
  r["rank"] = base.rank;
  r["num_standard_parameters"] = base.num_standard_parameters;
  nlohmann::json list = nlohmann::json::array();
  // The nominal (CAD) base values, when the model carries parameters: what
  // an identification is compared with.
  Eigen::VectorXd nominal;
  if (model.parameters()) nominal = base.K * model.ToVector(*model.parameters());
  for (int k = 0; k < base.rank; ++k) {
    nlohmann::json combination = nlohmann::json::object();
    for (int j = 0; j < base.num_standard_parameters; ++j) {
      if (base.K(k, j) != 0.0) {
        combination[base.standard_names[j]] = base.K(k, j);
      }
    }
    list.push_back({{"name", base.standard_names[base.independent[k]] + "R"},
                    {"expression", base.combinations[k]},
                    {"combination", combination}});
    if (nominal.size() > 0) list.back()["nominal_value"] = nominal(k);
  }
  r["base_parameters"] = list;
  nlohmann::json alone = nlohmann::json::array(),
                 combined = nlohmann::json::array(),
                 none = nlohmann::json::array();
  for (int j = 0; j < base.num_standard_parameters; ++j) {
    switch (base.identifiability[j]) {
      case Identifiability::kAlone:
        alone.push_back(base.standard_names[j]);
        break;
      case Identifiability::kInCombination:
        combined.push_back(base.standard_names[j]);
        break;
      case Identifiability::kUnidentifiable:
        none.push_back(base.standard_names[j]);
        break;
    }
  }
  r["identifiable_alone"] = alone;
  r["identifiable_in_combination"] = combined;
  r["unidentifiable"] = none;
  r["singular_value_gap"] = {
      {"smallest_kept", base.smallest_kept_singular_value},
      {"largest_dropped", base.largest_dropped_singular_value},
      {"scaling",
       "columns scaled to unit norm, values relative to the largest"}};
  r["singular_value_gap_from"] = base.gap_from_distances
                                     ? "greedy distances (no SVD above 800 "
                                       "standard parameters)"
                                     : "singular values";
  r["rank_pivoted_qr"] = base.rank_pivoted_qr;
  r["rank_spqr"] = base.rank_spqr;
  r["spqr_same_span"] = base.spqr_same_span;
  return r;
}

std::string FormatBaseParameters(const nlohmann::json& r) {
  std::ostringstream out;
  out << "model " << r["model"].get<std::string>() << ": "
      << r["rank"].get<int>() << " base parameters of "
      << r["num_standard_parameters"].get<int>() << " standard ones\n"
      << ChainLine(r);
  int k = 1;
  for (const auto& b : r["base_parameters"]) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%3d  ", k++);
    out << buf << b["expression"].get<std::string>() << "\n";
  }
  auto names = [](const nlohmann::json& list) {
    std::string s;
    for (const auto& x : list)
      s += (s.empty() ? "" : " ") + x.get<std::string>();
    return s.empty() ? std::string("(none)") : s;
  };
  out << "identifiable alone: " << names(r["identifiable_alone"]) << "\n";
  out << "only in combination: " << names(r["identifiable_in_combination"])
      << "\n";
  out << "not identifiable: " << names(r["unidentifiable"]) << "\n";
  out << "singular values (unit-scaled columns, relative): smallest kept "
      << r["singular_value_gap"]["smallest_kept"].get<double>()
      << ", largest dropped "
      << r["singular_value_gap"]["largest_dropped"].get<double>() << "\n";
  out << "rank by pivoted QR " << r["rank_pivoted_qr"].get<int>()
      << ", by SuiteSparseQR " << r["rank_spqr"].get<int>()
      << (r["spqr_same_span"].get<bool>() ? " (same span)"
                                          : " (DIFFERENT span)")
      << "\n";
  return out.str();
}

}  // namespace ident
