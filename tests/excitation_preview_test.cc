// excite --html: the preview page rendered by a real browser.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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
#include "tests/browser_page.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::DrawnPlot;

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
  const std::string dom = testing::RenderedDom(html);
  ASSERT_THAT(dom, ::testing::HasSubstr("data-rendered=\"yes\""));
  const std::map<std::string, DrawnPlot> plots = testing::Plots(dom);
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
    EXPECT_EQ(p.limit_lines(), limits);
    testing::ExpectTicksReadBack(p);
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
    // Torques are scaled to the data (5 % beyond it each way), the limits
    // drawn only where they fall inside, where they map back.
    const DrawnPlot& t = plots.at("tau" + j);
    const double lo = tau.col(i).minCoeff(), hi = tau.col(i).maxCoeff();
    EXPECT_NEAR(t.y0, lo - 0.05 * (hi - lo), 1e-9 * (hi - lo));
    EXPECT_NEAR(t.y1, hi + 0.05 * (hi - lo), 1e-9 * (hi - lo));
    const double limit = model.joint(i).limits.tau_max;
    const int inside = (limit >= t.y0 && limit <= t.y1) +
                       (-limit >= t.y0 && -limit <= t.y1);
    expect_series("tau" + j, log.t, tau.col(i), inside);
    for (const double y : t.limit_y) {
      EXPECT_NEAR(std::abs(t.Data({t.left, y}).y()), limit, 1e-5 * (hi - lo));
    }
    // The title says a limit off the scale is.
    const std::string title = model.joint(i).name + ": nominal torque (limit ±";
    const std::size_t at = dom.find(title);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(dom.substr(at, 80).find("off the scale") != std::string::npos,
              inside == 0);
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
  const std::string dom =
      testing::RenderedDom(csv.substr(0, csv.size() - 4) + ".html");
  const std::map<std::string, DrawnPlot> plots = testing::Plots(dom);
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
