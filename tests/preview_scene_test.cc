// The preview's 3D scene (three.js, bundled into the page) as a user opens
// it, in headless Chromium with WebGL through the software renderer: the
// script runs, the scene holds one mesh or capsule per collision shape, the
// links it draws at chosen times sit where the forward kinematics of the
// CSV's rows puts them (read back from the scene graph), the closest body
// pair it highlights is the closest by the capsules, and its pixels show
// an arm that moves. A 10 s, 1 kHz Panda with its meshes stays under 5 MB
// and draws its first frame under 2 s.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "excitation/self_collision.h"
#include "ident/dynamics/kinematics.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "tests/browser_page.h"
#include "tests/test_support.h"

namespace ident {
namespace {

std::string Html(const std::string& csv) {
  return csv.substr(0, csv.size() - 4) + ".html";
}

// Three drawn rows (a quarter, half and nine tenths in), as CSV row
// indices, with the hash that asks the scene for its poses there.
struct ChosenRows {
  std::vector<Eigen::Index> rows;
  std::string hash;
};
ChosenRows ChooseRows(const nlohmann::json& embedded) {
  const Eigen::Index stride = embedded["stride"].get<Eigen::Index>();
  const std::vector<double> t = embedded["t"].get<std::vector<double>>();
  ChosenRows chosen;
  chosen.hash = "poses=";
  for (const double at : {0.25, 0.5, 0.9}) {
    const size_t m = static_cast<size_t>(at * (t.size() - 1));
    chosen.rows.push_back(static_cast<Eigen::Index>(m) * stride);
    char time[32];
    std::snprintf(time, sizeof time, "%.17g", t[m]);
    chosen.hash += (at == 0.25 ? "" : ",") + std::string(time);
  }
  return chosen;
}

// The scene's readback holds a mesh or capsule per collision shape of the
// model, on its body, and at each chosen time every link's world matrix
// equals base * T_0^i of the CSV row's q; its highlighted pair is the body
// pair the capsules put closest.
void ExpectSceneMatchesTheModel(const RobotModel& model, const std::string& csv,
                                double link_distance) {
  const std::string first = testing::RenderedDom(Html(csv));
  ASSERT_THAT(first, ::testing::HasSubstr("data-scene=\"drawn\""));
  const nlohmann::json embedded =
      nlohmann::json::parse(testing::ElementText(first, "data"));
  const ChosenRows chosen = ChooseRows(embedded);
  const std::string dom = testing::RenderedDom(Html(csv), chosen.hash);
  const std::string text = testing::ElementText(dom, "scene-readback");
  ASSERT_FALSE(text.empty()) << "no readback in the DOM";
  const nlohmann::json readback = nlohmann::json::parse(text);

  const std::vector<ConvexShape>& shapes = model.collision_hulls();
  ASSERT_EQ(readback["shapes"].size(), shapes.size());
  for (size_t s = 0; s < shapes.size(); ++s) {
    EXPECT_EQ(readback["shapes"][s]["body"].get<int>(), shapes[s].body);
    const bool capsule = shapes[s].disc_radius == 0 &&
                         shapes[s].radius > 0 && shapes[s].points.size() <= 2;
    EXPECT_EQ(readback["shapes"][s]["kind"].get<std::string>(),
              capsule ? "capsule" : "hull");
  }

  // Hovering a shape's centre names a body of the model: its own, unless
  // another shape is in front of it (at least half of them are seen).
  const nlohmann::json& hover = readback["hover"];
  ASSERT_EQ(hover.size(), shapes.size());
  std::vector<std::string> names;
  for (int b = 0; b <= model.num_joints(); ++b) names.push_back(model.body_name(b));
  size_t own = 0;
  for (const auto& h : hover) {
    const std::string shown = h["shown"].get<std::string>();
    own += shown == model.body_name(h["body"].get<int>());
    EXPECT_TRUE(shown.empty() ||
                std::find(names.begin(), names.end(), shown) != names.end())
        << shown;
  }
  std::printf("hover: %zu of %zu shapes name their own body\n", own, shapes.size());
  EXPECT_GE(2 * own, shapes.size());

  const JointLog log = ReadJointLog(csv, model);
  // The body pairs the design kept apart (the SRDF's disabled ones left
  // out), else all that are not neighbours.
  const nlohmann::json excitation = nlohmann::json::parse(
      testing::FileContents(csv.substr(0, csv.size() - 4) + ".json"));
  const std::vector<std::pair<int, int>> pairs =
      excitation.contains("self_collision")
          ? excitation["self_collision"]["body_pairs"]
                .get<std::vector<std::pair<int, int>>>()
      : model.collision().empty()
          ? std::vector<std::pair<int, int>>{}
          : BodyPairs(SelfCollisionFromModel(model, link_distance));
  const int n = model.num_joints();
  ASSERT_EQ(readback["poses"].size(), chosen.rows.size());
  for (size_t c = 0; c < chosen.rows.size(); ++c) {
    const Eigen::Index k = chosen.rows[c];
    SCOPED_TRACE("row " + std::to_string(k));
    const nlohmann::json pose = readback["poses"][c];
    EXPECT_DOUBLE_EQ(pose["t"].get<double>(), log.t(k));
    const ForwardKinematicsResult fk =
        ForwardKinematics(model, log.q.row(k).transpose());
    ASSERT_EQ(pose["links"].size(), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const std::vector<double> drawn = pose["links"][i].get<std::vector<double>>();
      ASSERT_EQ(drawn.size(), 16u);
      const Eigen::Matrix4d expected = (model.base() * fk.link_poses[i]).matrix();
      EXPECT_LT((Eigen::Map<const Eigen::Matrix4d>(drawn.data()) - expected)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12)
          << "link " << i + 1;
    }
    // The closest pair by its capsules' surfaces.
    auto pose_of = [&](int body) {
      return body == 0 ? model.base() : model.base() * fk.link_poses[body - 1];
    };
    double nearest = std::numeric_limits<double>::infinity();
    std::string closest;
    for (const auto& [a, b] : pairs) {
      for (const Capsule& ca : model.collision()) {
        for (const Capsule& cb : model.collision()) {
          if (ca.body != a || cb.body != b) continue;
          const double d =
              ClosestPoints(pose_of(a) * ca.a, pose_of(a) * ca.b,
                            pose_of(b) * cb.a, pose_of(b) * cb.b)
                  .distance() -
              ca.radius - cb.radius;
          if (d < nearest) {
            nearest = d;
            closest = std::to_string(a) + "," + std::to_string(b);
          }
        }
      }
    }
    EXPECT_EQ(pose["closest"].get<std::string>(), closest);  // "" for none
  }
}

TEST(PreviewScene, ThePandasCapsulesArePosedByForwardKinematics) {
  const std::string model_path = testing::DatasetPath("panda/model.yaml");
  const std::string csv = testing::UniqueTempPath("scene_panda.csv");
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", model_path + " -o " + csv +
                    " --random --html --self-collision --link-distance 0.02");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  ExpectSceneMatchesTheModel(LoadRobotModel(model_path), csv, 0.02);
}

// A tree: the two_arms dataset's branches hang from their own parents.
TEST(PreviewScene, ATreesBranchesArePosedByForwardKinematics) {
  const std::string model_path = testing::DatasetPath("two_arms/model.yaml");
  const std::string csv = testing::UniqueTempPath("scene_tree.csv");
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", model_path + " -o " + csv + " --random --html");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  ExpectSceneMatchesTheModel(LoadRobotModel(model_path), csv, 0.0);
}

// A model without collision shapes (the Stanford arm's DH table, a
// prismatic joint among them) is drawn as sticks between its link
// frames, which stand where forward kinematics puts them.
TEST(PreviewScene, AModelWithoutShapesAndAPrismaticJointIsPosedToo) {
  const std::string model_path = testing::DatasetPath("stanford/model.yaml");
  const RobotModel model = LoadRobotModel(model_path);
  ASSERT_TRUE(model.collision_hulls().empty());
  const std::string csv = testing::UniqueTempPath("scene_stanford.csv");
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", model_path + " -o " + csv + " --random --html");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  ExpectSceneMatchesTheModel(model, csv, 0.0);
}

// Names are text, never markup: a model and a joint named to close the
// page's script element still give a page whose scripts all run.
TEST(PreviewScene, NamesThatLookLikeMarkupStayText) {
  const std::string dir = testing::UniqueTempPath("scene_markup_names");
  std::filesystem::create_directories(dir);
  std::string yaml = testing::FileContents(testing::DatasetPath("panda/model.yaml"));
  yaml.replace(yaml.find("name: panda"), 11,
               "name: \"</script><b>arm</b>\"");
  yaml.replace(yaml.find("name: j4"), 8, "name: \"</script>&amp;j4\"");
  std::ofstream(dir + "/model.yaml") << yaml;
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", dir + "/model.yaml -o " + dir + "/t.csv --random --period 4 "
                      "--rate 100 --html --self-collision");
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  const std::string dom = testing::RenderedDom(dir + "/t.html");
  EXPECT_THAT(dom, ::testing::HasSubstr("data-scene=\"drawn\""));
  EXPECT_THAT(dom, ::testing::HasSubstr("data-rendered=\"yes\""));
  EXPECT_EQ(dom.find("<b>arm</b>"), std::string::npos);
  EXPECT_THAT(dom, ::testing::HasSubstr("&lt;/script&gt;&amp;amp;j4: position"));
}

// Pixels that are not the background's colour, and pixels that differ
// between two screenshots (any channel by more than 8 of 255).
double DrawnFraction(const testing::Screenshot& s) {
  long drawn = 0;
  for (size_t p = 0; p + 3 < s.rgba.size(); p += 4) {
    drawn += std::abs(s.rgba[p] - 0xf4) > 8 || std::abs(s.rgba[p + 1] - 0xf6) > 8 ||
             std::abs(s.rgba[p + 2] - 0xf8) > 8;
  }
  return static_cast<double>(drawn) / (s.width * s.height);
}
double ChangedFraction(const testing::Screenshot& a, const testing::Screenshot& b) {
  long changed = 0;
  for (size_t p = 0; p < a.rgba.size(); ++p) {
    changed += std::abs(a.rgba[p] - b.rgba[p]) > 8;
  }
  return static_cast<double>(changed) / (a.width * a.height);
}

// The screenshots in docs/ are these; IDENT_UPDATE_DOCS_IMAGES=1 rewrites
// them.
std::string DocsImage(const std::string& name) {
  const char* update = std::getenv("IDENT_UPDATE_DOCS_IMAGES");
  if (update == nullptr || std::string(update) != "1") return "";
  return std::string(IDENT_DOCS_DIR) + "/images/" + name;
}

// The Panda as others describe it (../shared/robots: URDF, collision
// meshes), 10 s at 1 kHz: every mesh drawn as its hull, the links where
// forward kinematics puts them, the page under 5 MB, its first frame under
// 2 s (the median of three openings), and screenshots at two times that
// show an arm, and a different pose.
TEST(PreviewScene, APandaWithMeshesAtOneKilohertz) {
  const std::string robots = std::string(IDENT_SHARED_DATA_DIR) +
                             "/../robots/example-robot-data/robots";
  if (!std::filesystem::exists(robots)) {
    GTEST_SKIP() << "../shared/robots is not beside this checkout";
  }
  const std::string dir = testing::UniqueTempPath("scene_panda_urdf");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/model.yaml")
      << "name: panda\nurdf: " << robots
      << "/panda_description/urdf/panda.urdf\ntip: panda_link8\n"
         "gravity: [0, 0, -9.81]\nlimits:\n"
         "  panda_joint1: {qdd: 15}\n  panda_joint2: {qdd: 7.5}\n"
         "  panda_joint3: {qdd: 10}\n  panda_joint4: {qdd: 12.5}\n"
         "  panda_joint5: {qdd: 15}\n  panda_joint6: {qdd: 20}\n"
         "  panda_joint7: {qdd: 20}\n";
  const std::string csv = dir + "/t.csv";
  const testing::ProgramRun excite = testing::RunProgram(
      "excite", dir + "/model.yaml --random --self-collision --period 10 "
                      "--rate 1000 --html -o " + csv);
  ASSERT_EQ(excite.exit_code, 0) << excite.err;
  // --html reads the meshes even without --self-collision, but the
  // trajectory is the one excite designs without the page, to the byte.
  for (const char* page : {" --html", ""}) {
    const testing::ProgramRun run = testing::RunProgram(
        "excite", dir + "/model.yaml --period 4 --rate 100 --iterations 5 -o " +
                      dir + "/design" + (*page ? "_page" : "") + ".csv" + page);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  EXPECT_EQ(testing::FileContents(dir + "/design_page.csv"),
            testing::FileContents(dir + "/design.csv"));
  ModelLoadOptions meshes;
  meshes.collision_meshes = true;
  const RobotModel model = LoadRobotModel(dir + "/model.yaml", meshes);
  ASSERT_EQ(model.num_joints(), 7);
  EXPECT_EQ(ReadJointLog(csv, model).num_samples(), 10001);
  const auto bytes = std::filesystem::file_size(Html(csv));
  EXPECT_LT(bytes, 5u << 20);
  std::printf("preview: %.2f MB\n", bytes / 1048576.0);

  std::vector<double> first_frame_ms;
  for (int k = 0; k < 3; ++k) {
    const std::string dom = testing::RenderedDom(Html(csv));
    ASSERT_THAT(dom, ::testing::HasSubstr("data-scene=\"drawn\""));
    const std::string tag = dom.substr(dom.find("<body"), 400);
    first_frame_ms.push_back(std::stod(testing::Attribute(tag, "data-first-frame-ms")));
  }
  std::sort(first_frame_ms.begin(), first_frame_ms.end());
  std::printf("first frame: %.0f ms (median of 3)\n", first_frame_ms[1]);
  EXPECT_LT(first_frame_ms[1], 2000.0);

  ExpectSceneMatchesTheModel(model, csv, 0.0);
  for (const ConvexShape& s : model.collision_hulls()) {
    EXPECT_GT(s.points.size(), 2u) << "body " << s.body << ": not a mesh";
  }

  const testing::Screenshot early =
      testing::TakeScreenshot(Html(csv), "t=2&scene-only", 900, 700,
                              DocsImage("panda_preview_scene.png"));
  const testing::Screenshot late =
      testing::TakeScreenshot(Html(csv), "t=6&scene-only", 900, 700);
  ASSERT_TRUE(early.ok() && late.ok());
  std::printf("drawn: %.3f and %.3f of the pixels, %.3f changed\n",
              DrawnFraction(early), DrawnFraction(late),
              ChangedFraction(early, late));
  EXPECT_GT(DrawnFraction(early), 0.05);
  EXPECT_GT(DrawnFraction(late), 0.05);
  EXPECT_GT(ChangedFraction(early, late), 0.005);
  // The page as it opens: the numbers, the arm, the first plots.
  const testing::Screenshot page = testing::TakeScreenshot(
      Html(csv), "t=4", 1200, 1400, DocsImage("panda_preview.png"));
  ASSERT_TRUE(page.ok());
  EXPECT_GT(DrawnFraction(page), 0.05);
}

}  // namespace
}  // namespace ident
