#include "tests/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "ident/model/model_file.h"

namespace ident::testing {

::testing::AssertionResult MatricesNear(const Eigen::MatrixXd& a,
                                        const Eigen::MatrixXd& b,
                                        double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "sizes differ: " << a.rows() << "x" << a.cols() << " vs "
           << b.rows() << "x" << b.cols();
  }
  double worst = -1.0;
  Eigen::Index wi = 0, wj = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double excess =
          std::abs(a(i, j) - b(i, j)) - tol * std::max(1.0, std::abs(b(i, j)));
      if (!(excess <= worst) || std::isnan(excess)) {
        worst = excess;
        wi = i;
        wj = j;
      }
    }
  }
  if (a.allFinite() && b.allFinite() && worst <= 0.0) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "worst entry (" << wi << ", " << wj << "): " << a(wi, wj) << " vs "
         << b(wi, wj) << ", difference " << std::abs(a(wi, wj) - b(wi, wj))
         << " > tolerance " << tol << " * max(1, |b|)";
}

std::string DatasetPath(const std::string& relative) {
  return std::string(IDENT_DATASETS_DIR) + "/" + relative;
}

RobotModel LoadDataset(const std::string& name) {
  return LoadRobotModel(DatasetPath(name + "/model.yaml"));
}

DynamicParameters RandomParameters(const RobotModel& model, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DynamicParameters p = model.ZeroParameters();
  for (int i = 0; i < model.num_joints(); ++i) {
    const double m = 0.5 + 4.5 * u(*rng);
    // A solid box of random sides: its principal moments always satisfy the
    // triangle inequalities.
    const double x = 0.05 + 0.3 * u(*rng), y = 0.05 + 0.3 * u(*rng),
                 z = 0.05 + 0.3 * u(*rng);
    const Eigen::Vector3d principal(m * (y * y + z * z) / 12,
                                    m * (x * x + z * z) / 12,
                                    m * (x * x + y * y) / 12);
    const Eigen::Quaterniond rotation =
        Eigen::Quaterniond(
            u(*rng) - 0.5, u(*rng) - 0.5, u(*rng) - 0.5, u(*rng) - 0.5)
            .normalized();
    const Eigen::Matrix3d R = rotation.toRotationMatrix();
    const Eigen::Vector3d c(
        0.4 * u(*rng) - 0.2, 0.4 * u(*rng) - 0.2, 0.4 * u(*rng) - 0.2);
    p.links.col(i) =
        LinkParametersFromCom(m, c, R * principal.asDiagonal() * R.transpose());
    p.drive.col(i) << 0.01 + 0.5 * u(*rng), u(*rng), u(*rng), u(*rng) - 0.5;
  }
  return p;
}

void RandomState(const RobotModel& model,
                 std::mt19937* rng,
                 Eigen::VectorXd* q,
                 Eigen::VectorXd* qd,
                 Eigen::VectorXd* qdd) {
  const int n = model.num_joints();
  std::normal_distribution<double> normal;
  q->resize(n);
  qd->resize(n);
  qdd->resize(n);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = model.joint(i).limits;
    (*q)(i) = std::uniform_real_distribution<double>(l.q_min, l.q_max)(*rng);
    (*qd)(i) = normal(*rng);
    (*qdd)(i) = normal(*rng);
  }
}

std::string UniqueTempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + std::to_string(getpid()) + "_" + name;
}

std::string FileContents(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> ListFolder(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    names.push_back(std::filesystem::relative(entry.path(), dir).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

double SeedZSquared(const Eigen::VectorXd& error, const Eigen::VectorXd& std,
                    std::vector<double>* z) {
  const Eigen::VectorXd seed = error.cwiseQuotient(std);
  if (z != nullptr) z->insert(z->end(), seed.data(), seed.data() + seed.size());
  return seed.squaredNorm() / static_cast<double>(seed.size());
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::vector<double> ReportZ(const nlohmann::json& report,
                            const nlohmann::json& truth) {
  std::vector<double> z;
  for (const auto& b : report["base_parameters"]) {
    double expected = 0.0;
    for (const auto& [name, coefficient] : b["combination"].items()) {
      expected += coefficient.get<double>() * truth[name].get<double>();
    }
    z.push_back((b["value"].get<double>() - expected) /
                b["std"].get<double>());
  }
  return z;
}

MeanZSquared TestMeanZSquared(const std::vector<double>& per_seed) {
  // Student's t, two-sided 1 %, by degrees of freedom 1..30.
  static const double kT99[] = {63.657, 9.925, 5.841, 4.604, 4.032, 3.707,
                                3.499,  3.355, 3.250, 3.169, 3.106, 3.055,
                                3.012,  2.977, 2.947, 2.921, 2.898, 2.878,
                                2.861,  2.845, 2.831, 2.819, 2.807, 2.797,
                                2.787,  2.779, 2.771, 2.763, 2.756, 2.750};
  const std::size_t n = per_seed.size();
  IDENT_DEMAND(n >= 2 && n <= 31);
  MeanZSquared out;
  for (const double m : per_seed) out.mean += m / n;
  double variance = 0;
  for (const double m : per_seed) {
    variance += (m - out.mean) * (m - out.mean) / (n - 1);
  }
  out.standard_error = std::sqrt(variance / n);
  out.t = (out.mean - 1.0) / out.standard_error;
  out.critical = kT99[n - 2];
  return out;
}

ProgramRun RunProgram(const std::string& program, const std::string& args) {
  // One stderr file per process and call: ctest runs cases in parallel.
  static int calls = 0;
  const std::string err_path =
      UniqueTempPath(program + "_stderr_" + std::to_string(calls++) + ".txt");
  const std::string command = std::string(IDENT_BINARY_DIR) + "/ident/" +
                              program + " " + args + " 2>" + err_path;
  ProgramRun r;
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  size_t got;
  while ((got = fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    r.out.append(buffer, got);
  }
  const int status = pclose(pipe);
  // Death by a signal is no exit code: WEXITSTATUS would read 0 there.
  r.exit_code = WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                : WIFEXITED(status) ? WEXITSTATUS(status)
                                    : -1;
  r.signaled = WIFSIGNALED(status) ||
               (WIFEXITED(status) && WEXITSTATUS(status) > 128);
  std::ifstream err(err_path);
  r.err.assign(std::istreambuf_iterator<char>(err), {});
  return r;
}

JointLog FourierTrajectory(const RobotModel& model,
                           double seconds,
                           double rate_hz,
                           int harmonics,
                           std::uint32_t seed) {
  const int n = model.num_joints();
  const Eigen::Index N = static_cast<Eigen::Index>(seconds * rate_hz) + 1;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const double wf = 2 * M_PI * 0.1;
  Eigen::MatrixXd a(n, harmonics), b(n, harmonics);
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < harmonics; ++l) {
      a(i, l) = normal(rng);
      b(i, l) = normal(rng);
    }
  }
  JointLog t = JointLog::Trajectory(N, n);
  for (Eigen::Index k = 0; k < N; ++k) t.t(k) = k / rate_hz;
  for (int i = 0; i < n; ++i) {
    for (int l = 1; l <= harmonics; ++l) {
      const double w = wf * l;
      for (Eigen::Index k = 0; k < N; ++k) {
        const double s = std::sin(w * t.t(k)), c = std::cos(w * t.t(k));
        t.q(k, i) += a(i, l - 1) * s + b(i, l - 1) * c;
        t.qd(k, i) += w * (a(i, l - 1) * c - b(i, l - 1) * s);
        t.qdd(k, i) -= w * w * (a(i, l - 1) * s + b(i, l - 1) * c);
      }
    }
    const JointLimits& lim = model.joint(i).limits;
    const double peak = t.q.col(i).cwiseAbs().maxCoeff();
    const double scale = 0.25 * (lim.q_max - lim.q_min) / peak;
    const double mid = 0.5 * (lim.q_max + lim.q_min);
    t.q.col(i) = (t.q.col(i) * scale).array() + mid;
    t.qd.col(i) *= scale;
    t.qdd.col(i) *= scale;
  }
  return t;
}

const std::vector<std::string>& ShippedModels() {
  static const std::vector<std::string> kModels = {
      "planar2", "uarm2", "puma560", "stanford", "panda", "tx40"};
  return kModels;
}

RobotModel WithDrive(const RobotModel& model, const DriveModel& drive) {
  RobotDescription d = model.description();
  d.drive = drive;
  return RobotModel(d);
}

RobotModel WithGravity(const RobotModel& model, const Eigen::Vector3d& g) {
  RobotDescription d = model.description();
  d.gravity = g;
  return RobotModel(d);
}

}  // namespace ident::testing
