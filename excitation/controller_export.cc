#include "excitation/controller_export.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "ident/support/error.h"

namespace ident {
namespace {

// The shortest text that reads back to x (at most 17 digits); -0 as 0.
std::string Digits17(double x) {
  if (x == 0) return "0";
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, x);
    if (std::strtod(text, nullptr) == x) break;
  }
  return text;
}

// [a, b, c] of row k of m.
std::string Row(const Eigen::MatrixXd& m, Eigen::Index k) {
  std::string out = "[";
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    out += (j == 0 ? "" : ", ") + Digits17(m(k, j));
  }
  return out + "]";
}

// A name as a YAML double-quoted scalar.
std::string Quoted(const std::string& name) {
  std::string out = "\"";
  for (const char c : name) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string FollowJointTrajectoryGoalYaml(
    const std::vector<std::string>& joint_names,
    const JointLog& samples,
    double rate) {
  const Eigen::Index n = samples.q.cols();
  IDENT_THROW_UNLESS(static_cast<Eigen::Index>(joint_names.size()) == n,
                     "--export ros2: expected a name per joint (", n,
                     "), got ", joint_names.size());
  IDENT_THROW_UNLESS(rate > 0 && std::isfinite(rate),
                     "--export ros2: expected a positive rate, got ", rate);
  std::ostringstream out;
  out << "# control_msgs/action/FollowJointTrajectory goal, written by ident "
         "excite: "
      << samples.num_samples() << " samples at " << rate << " Hz\n";
  out << "trajectory:\n  joint_names: [";
  for (Eigen::Index j = 0; j < n; ++j) {
    out << (j == 0 ? "" : ", ") << Quoted(joint_names[j]);
  }
  out << "]\n  points:\n";
  for (Eigen::Index k = 0; k < samples.num_samples(); ++k) {
    // On the controller's period exactly: k / rate to the nanosecond.
    const std::int64_t ns = std::llround(static_cast<double>(k) * 1e9 / rate);
    out << "    - positions: " << Row(samples.q, k) << "\n"
        << "      velocities: " << Row(samples.qd, k) << "\n"
        << "      accelerations: " << Row(samples.qdd, k) << "\n"
        << "      time_from_start: {sec: " << ns / 1000000000
        << ", nanosec: " << ns % 1000000000 << "}\n";
  }
  return out.str();
}

void CheckUrScriptExport(int num_joints, double rate,
                         const UrScriptOptions& options) {
  IDENT_THROW_UNLESS(num_joints == 6,
                     "--export urscript: expected a 6-joint UR arm, got ",
                     num_joints, " joints");
  const double steps = 500.0 / rate;  // controller periods per sample
  IDENT_THROW_UNLESS(
      rate > 0 && std::abs(steps - std::round(steps)) < 1e-9 && steps >= 1,
      "--export urscript: expected a --rate whose period is a multiple of "
      "the UR controller's 2 ms (500, 250, 125 Hz ...), got ", rate, " Hz");
  IDENT_THROW_UNLESS(
      options.lookahead_time >= 0.03 && options.lookahead_time <= 0.2,
      "--lookahead-time: expected 0.03 to 0.2 s, got ", options.lookahead_time);
  IDENT_THROW_UNLESS(options.gain >= 100 && options.gain <= 2000,
                     "--servo-gain: expected 100 to 2000, got ", options.gain);
}

std::string UrScriptProgram(const JointLog& samples,
                            double rate,
                            const UrScriptOptions& options) {
  CheckUrScriptExport(static_cast<int>(samples.q.cols()), rate, options);
  IDENT_THROW_UNLESS(samples.num_samples() > 0,
                     "--export urscript: expected samples, got none");
  const Eigen::Index last = samples.num_samples() - 1;
  std::ostringstream out;
  out << "# Excitation trajectory for a UR arm, written by ident excite: "
      << samples.num_samples() << " samples at " << rate << " Hz.\n"
      << "# It starts with a movej to the first sample: the arm moves there "
         "from wherever it is.\n"
      << "def ident_excitation():\n"
      << "  q = [";
  for (Eigen::Index k = 0; k <= last; ++k) {
    out << (k == 0 ? "" : ",\n       ") << Row(samples.q, k);
  }
  out << "]\n"
      << "  movej(q[0], a=" << Digits17(options.approach_acceleration)
      << ", v=" << Digits17(options.approach_speed) << ")\n"
      << "  i = 0\n"
      << "  while i < " << samples.num_samples() << ":\n"
      << "    servoj(q[i], t=" << Digits17(1.0 / rate)
      << ", lookahead_time=" << Digits17(options.lookahead_time)
      << ", gain=" << Digits17(options.gain) << ")\n"
      << "    i = i + 1\n"
      << "  end\n"
      << "  stopj(" << Digits17(options.approach_acceleration * 4) << ")\n"
      << "end\n"
      << "ident_excitation()\n";
  return out.str();
}

}  // namespace ident
