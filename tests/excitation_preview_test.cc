// excite --html: the preview page rendered by a real browser.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

// What a plot drew: its axis ranges, plot area and points (pixels).
struct DrawnPlot {
  double x0, x1, y0, y1, left, top, width, height;
  std::vector<Eigen::Vector2d> points;
  int limit_lines = 0;
  // A drawn point back in data units.
  Eigen::Vector2d Data(const Eigen::Vector2d& p) const {
    return {x0 + (p.x() - left) / width * (x1 - x0),
            y1 - (p.y() - top) / height * (y1 - y0)};
  }
};

std::string Attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos) return "";
  const std::size_t begin = at + key.size();
  return tag.substr(begin, tag.find('"', begin) - begin);
}

// Every <svg class="plot"> of the rendered DOM by its data-series.
std::map<std::string, DrawnPlot> Plots(const std::string& dom) {
  std::map<std::string, DrawnPlot> plots;
  for (std::size_t at = dom.find("<svg "); at != std::string::npos;
       at = dom.find("<svg ", at + 1)) {
    const std::string tag = dom.substr(at, dom.find('>', at) - at);
    if (Attribute(tag, "class") != "plot") continue;
    const std::size_t end = dom.find("</svg>", at);
    const std::string body = dom.substr(at, end - at);
    DrawnPlot p;
    p.x0 = std::stod(Attribute(tag, "data-x0"));
    p.x1 = std::stod(Attribute(tag, "data-x1"));
    p.y0 = std::stod(Attribute(tag, "data-y0"));
    p.y1 = std::stod(Attribute(tag, "data-y1"));
    p.left = std::stod(Attribute(tag, "data-left"));
    p.top = std::stod(Attribute(tag, "data-top"));
    p.width = std::stod(Attribute(tag, "data-width"));
    p.height = std::stod(Attribute(tag, "data-height"));
    for (std::size_t l = body.find("class=\"limit\""); l != std::string::npos;
         l = body.find("class=\"limit\"", l + 1)) {
      ++p.limit_lines;
    }
    const std::size_t polyline = body.find("<polyline ");
    if (polyline != std::string::npos) {
      std::istringstream points(Attribute(
          body.substr(polyline, body.find('>', polyline) - polyline),
          "points"));
      double x, y;
      char comma;
      while (points >> x >> comma >> y) p.points.emplace_back(x, y);
    }
    plots[Attribute(tag, "data-series")] = p;
  }
  return plots;
}

std::string StdoutOf(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[65536];
  std::size_t got;
  while ((got = fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    out.append(buffer, got);
  }
  pclose(pipe);
  return out;
}

// The page excite --html writes, opened in headless Chromium: its script
// ran (the plots exist only in the rendered DOM), every joint has its q,
// qd, qdd and tau plot with the limits drawn, and every drawn point maps
// back to the CSV's numbers (tau: the nominal inverse dynamics of the CSV's
// rows; the flange: its forward kinematics in the world frame; the closest
// link pairs: their capsules' surface distance).
TEST(ExcitePreview, ChromiumRendersPlotsThatHoldTheCsvNumbers) {
  const std::string model_path = testing::DatasetPath("panda/model.yaml");
  const RobotModel model = LoadRobotModel(model_path);
  const int n = model.num_joints();
  const std::string csv = testing::UniqueTempPath("preview.csv");
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", model_path + " -o " + csv +
                    " --random --html --floor 0.1 --box -1,-1,0,1,1,1.3"
                    " --self-collision --link-distance 0.02");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  const std::string html = csv.substr(0, csv.size() - 4) + ".html";
  ASSERT_TRUE(std::filesystem::exists(html));
  ASSERT_EQ(system("command -v chromium >/dev/null"), 0)
      << "chromium is missing: scripts/install_deps.sh installs it";
  const std::string profile = testing::UniqueTempPath("chromium_profile");
  const std::string dom = StdoutOf(
      "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage"
      " --user-data-dir=" + profile + " --dump-dom file://" + html +
      " 2>/dev/null");
  std::filesystem::remove_all(profile);
  ASSERT_THAT(dom, ::testing::HasSubstr("data-rendered=\"yes\""));
  const std::map<std::string, DrawnPlot> plots = Plots(dom);
  // Per joint 4, the flange 2, the 4 closest link pairs.
  ASSERT_EQ(plots.size(), static_cast<std::size_t>(4 * n + 2 + 4));

  const JointLog log = ReadJointLog(csv, model);
  const Eigen::Index N = log.num_samples();
  InverseDynamicsWorkspace ws(model);
  Eigen::MatrixXd tau(N, n), flange(N, 3);
  Eigen::VectorXd torque(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::VectorXd q = log.q.row(k).transpose();
    InverseDynamics(model, *model.parameters(), q, log.qd.row(k).transpose(),
                    log.qdd.row(k).transpose(), &ws, torque);
    tau.row(k) = torque.transpose();
    flange.row(k) = (model.base() *
                     ForwardKinematics(model, q).end_effector.translation())
                        .transpose();
  }
  // Drawn to 1/1000 px: the values to 1e-5 of each axis's range.
  auto expect_series = [&](const std::string& name, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& y, int limits) {
    SCOPED_TRACE(name);
    ASSERT_EQ(plots.count(name), 1u);
    const DrawnPlot& p = plots.at(name);
    ASSERT_EQ(static_cast<Eigen::Index>(p.points.size()), N);
    EXPECT_EQ(p.limit_lines, limits);
    const double tx = 1e-5 * (p.x1 - p.x0), ty = 1e-5 * (p.y1 - p.y0);
    int off = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::Vector2d v = p.Data(p.points[k]);
      off += std::abs(v.x() - x(k)) > tx || std::abs(v.y() - y(k)) > ty;
    }
    EXPECT_EQ(off, 0);
  };
  for (int i = 0; i < n; ++i) {
    const std::string j = std::to_string(i + 1);
    expect_series("q" + j, log.t, log.q.col(i), 2);
    expect_series("qd" + j, log.t, log.qd.col(i), 2);
    expect_series("qdd" + j, log.t, log.qdd.col(i), 2);
    expect_series("tau" + j, log.t, tau.col(i), 2);
  }
  expect_series("flange_xy", flange.col(0), flange.col(1), 1);  // the box
  expect_series("flange_xz", flange.col(0), flange.col(2), 2);  // and floor
  // Link pairs: surface distances from the capsules, pair by pair.
  int pairs = 0;
  for (const auto& [name, plot] : plots) {
    int a, b;
    if (std::sscanf(name.c_str(), "link_distance_%d_%d", &a, &b) != 2) continue;
    ++pairs;
    Eigen::VectorXd d(N);
    for (Eigen::Index k = 0; k < N; ++k) {
      const ForwardKinematicsResult fk =
          ForwardKinematics(model, log.q.row(k).transpose());
      auto pose = [&](int body) {
        return body == 0 ? Eigen::Isometry3d::Identity()
                         : fk.link_poses[body - 1];
      };
      d(k) = std::numeric_limits<double>::infinity();
      for (const Capsule& ca : model.collision()) {
        for (const Capsule& cb : model.collision()) {
          if (ca.body != a || cb.body != b) continue;
          const SegmentClosestPoints c =
              ClosestPoints(pose(a) * ca.a, pose(a) * ca.b, pose(b) * cb.a,
                            pose(b) * cb.b);
          d(k) = std::min(d(k), c.distance() - ca.radius - cb.radius);
        }
      }
    }
    expect_series(name, log.t, d, 1);  // the link distance
    EXPECT_GE(d.minCoeff(), 0.02) << name;
  }
  EXPECT_EQ(pairs, 4);
}

// A tree's preview draws every leaf's path, not only the last joint's: the
// two_arms dataset's head, left finger and right hand, traced back to
// their links' forward kinematics.
TEST(ExcitePreview, ATreesPreviewDrawsEveryLeafsPath) {
  const std::string model_path = testing::DatasetPath("two_arms/model.yaml");
  const RobotModel model = LoadRobotModel(model_path);
  const std::string csv = testing::UniqueTempPath("tree_preview.csv");
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", model_path + " -o " + csv + " --random --html");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  ASSERT_EQ(system("command -v chromium >/dev/null"), 0)
      << "chromium is missing: scripts/install_deps.sh installs it";
  const std::string profile = testing::UniqueTempPath("chromium_profile_tree");
  const std::string dom = StdoutOf(
      "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage"
      " --user-data-dir=" + profile + " --dump-dom file://" +
      csv.substr(0, csv.size() - 4) + ".html 2>/dev/null");
  std::filesystem::remove_all(profile);
  const std::map<std::string, DrawnPlot> plots = Plots(dom);
  const JointLog log = ReadJointLog(csv, model);
  // head_pan (1) and left_finger_joint (5) are leaves; right_elbow (8), the
  // last joint, carries the flange.
  for (const int joint : {1, 5}) {
    for (const std::string view : {"_xy", "_xz"}) {
      const std::string name = "tip" + std::to_string(joint) + view;
      SCOPED_TRACE(name);
      ASSERT_EQ(plots.count(name), 1u);
      const DrawnPlot& p = plots.at(name);
      ASSERT_EQ(static_cast<Eigen::Index>(p.points.size()), log.num_samples());
      const double tx = 1e-5 * (p.x1 - p.x0), ty = 1e-5 * (p.y1 - p.y0);
      int off = 0;
      for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
        const Eigen::Vector3d at =
            model.base() * ForwardKinematics(model, log.q.row(k).transpose())
                               .link_poses[joint - 1]
                               .translation();
        const Eigen::Vector2d v = p.Data(p.points[k]);
        off += std::abs(v.x() - at.x()) > tx ||
               std::abs(v.y() - (view == "_xy" ? at.y() : at.z())) > ty;
      }
      EXPECT_EQ(off, 0);
    }
  }
  EXPECT_EQ(plots.count("tip8_xy"), 0u);
  EXPECT_EQ(plots.count("flange_xy"), 1u);
}

}  // namespace
}  // namespace ident
