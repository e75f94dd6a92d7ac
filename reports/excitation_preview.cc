#include "reports/excitation_preview.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "reports/html_text.h"
#include "reports/preview_scene.h"
#include "reports/web_scripts.h"

namespace ident {
namespace {

// At most this many rows are drawn: a 1 kHz, 13 s trajectory has 13 334.
constexpr Eigen::Index kMaxDrawnRows = 2000;
// Link pairs drawn, the closest over the trajectory first.
constexpr size_t kDrawnLinkPairs = 4;

nlohmann::json FiniteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// The data the script draws: times, per joint its series and limits, the
// flange path, floor and box.
nlohmann::json PreviewData(const RobotModel& model,
                           const ExcitationOptions& design,
                           const JointLog& log,
                           const nlohmann::json& excitation) {
  const int n = model.num_joints();
  const Eigen::Index N = log.num_samples();
  const Eigen::Index stride = std::max<Eigen::Index>(
      1, (N + kMaxDrawnRows - 1) / kMaxDrawnRows);
  const bool torques = model.parameters().has_value();
  nlohmann::json data;
  data["model"] = model.name();
  data["stride"] = stride;
  std::vector<double> t;
  std::vector<std::vector<double>> q(n), qd(n), qdd(n), tau(n);
  std::vector<double> x, y, z;
  // A tree's other leaves (an arm's hand, a finger): their link origins'
  // paths, beside the flange's (the last joint's link).
  std::vector<int> tips;
  for (int i = 0; i + 1 < n; ++i) {
    bool leaf = true;
    for (int k = i + 1; k < n && leaf; ++k) leaf = model.parent(k) != i;
    if (leaf) tips.push_back(i);
  }
  std::vector<std::vector<double>> tip_x(tips.size()), tip_y(tips.size()),
      tip_z(tips.size());
  // Self-collision: per body pair its surface distance at each drawn row.
  const SelfCollisionLimits* sc = design.workspace.self_collision
                                      ? &*design.workspace.self_collision
                                      : nullptr;
  const std::vector<std::pair<int, int>> pairs =
      sc != nullptr ? BodyPairs(*sc) : std::vector<std::pair<int, int>>{};
  std::vector<std::vector<double>> distances(pairs.size());
  InverseDynamicsWorkspace ws(model);
  Eigen::VectorXd torque(n);
  for (Eigen::Index k = 0; k < N; k += stride) {
    t.push_back(log.t(k));
    const Eigen::VectorXd qk = log.q.row(k).transpose();
    if (torques) {
      InverseDynamics(model, *model.parameters(), qk,
                      log.qd.row(k).transpose(), log.qdd.row(k).transpose(),
                      &ws, torque);
    }
    for (int i = 0; i < n; ++i) {
      q[i].push_back(log.q(k, i));
      qd[i].push_back(log.qd(k, i));
      qdd[i].push_back(log.qdd(k, i));
      if (torques) tau[i].push_back(torque(i));
    }
    const ForwardKinematicsResult fk = ForwardKinematics(model, qk);
    const Eigen::Vector3d flange = model.base() * fk.end_effector.translation();
    if (!pairs.empty()) {
      const Eigen::VectorXd d = BodyPairDistances(*sc, fk);
      for (size_t p = 0; p < pairs.size(); ++p) distances[p].push_back(d(p));
    }
    x.push_back(flange.x());
    y.push_back(flange.y());
    z.push_back(flange.z());
    for (size_t k2 = 0; k2 < tips.size(); ++k2) {
      const Eigen::Vector3d p =
          model.base() * fk.link_poses[tips[k2]].translation();
      tip_x[k2].push_back(p.x());
      tip_y[k2].push_back(p.y());
      tip_z[k2].push_back(p.z());
    }
  }
  data["t"] = t;
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = model.joint(i).limits;
    const double tau_max = design.torque_limits
                               ? l.tau_max / design.torque_margin
                               : l.tau_max;
    nlohmann::json joint = {
        {"name", model.joint(i).name},
        {"prismatic", model.joint(i).type == JointType::kPrismatic},
        {"q", q[i]},
        {"qd", qd[i]},
        {"qdd", qdd[i]},
        {"limits",
         {{"q", {FiniteOrNull(l.q_min), FiniteOrNull(l.q_max)}},
          {"qd", FiniteOrNull(l.qd_max)},
          {"qdd", FiniteOrNull(l.qdd_max)},
          {"tau", FiniteOrNull(tau_max)}}}};
    if (torques) joint["tau"] = tau[i];
    data["joints"].push_back(joint);
  }
  data["flange"] = {{"x", x}, {"y", y}, {"z", z}};
  data["tips"] = nlohmann::json::array();
  for (size_t k = 0; k < tips.size(); ++k) {
    data["tips"].push_back({{"joint", tips[k] + 1},
                            {"link", model.body_name(tips[k] + 1)},
                            {"x", tip_x[k]},
                            {"y", tip_y[k]},
                            {"z", tip_z[k]}});
  }
  if (design.workspace.floor) data["floor"] = *design.workspace.floor;
  if (design.workspace.box) {
    const Eigen::Vector3d lo = design.workspace.box->min();
    const Eigen::Vector3d hi = design.workspace.box->max();
    data["box"] = {{"min", {lo.x(), lo.y(), lo.z()}},
                   {"max", {hi.x(), hi.y(), hi.z()}}};
  }
  if (!pairs.empty()) {
    // The closest pairs over the whole trajectory, closest first.
    std::vector<size_t> order(pairs.size());
    for (size_t p = 0; p < order.size(); ++p) order[p] = p;
    auto smallest = [&](size_t p) {
      return *std::min_element(distances[p].begin(), distances[p].end());
    };
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return smallest(a) < smallest(b); });
    nlohmann::json closest = nlohmann::json::array();
    for (size_t k = 0; k < std::min<size_t>(kDrawnLinkPairs, order.size());
         ++k) {
      const auto& [a, b] = pairs[order[k]];
      nlohmann::json pair = {{"bodies", {a, b}},
                             {"links", {model.body_name(a), model.body_name(b)}},
                             {"distance", distances[order[k]]}};
      // The true shapes' smallest distance on the dense grid, from the
      // excitation's JSON.
      if (excitation.contains("self_collision")) {
        for (const auto& c : excitation["self_collision"].value(
                 "closest", nlohmann::json::array())) {
          if (c["bodies"] == nlohmann::json({a, b})) {
            pair["shape_distance"] = c["distance"];
          }
        }
      }
      closest.push_back(pair);
    }
    data["link_pairs"] = closest;
    data["min_link_distance"] = sc->min_distance;
  }
  data["margins"] = excitation.at("margins_dense_grid");
  // The 3D view's closest pair: the design's self-collision limits, else
  // the model's capsules when it has them (the preview shows them anyway).
  std::optional<SelfCollisionLimits> own;
  if (sc == nullptr && !model.collision().empty() &&
      model.collision_error().empty()) {
    own = SelfCollisionFromModel(model, 0.0);
  }
  data["scene"] = PreviewSceneData(model, sc != nullptr ? sc : own ? &*own : nullptr,
                                   log, stride);
  return data;
}



// The numbers first: the trajectory, its conditioning and each
// constraint's smallest margin on the dense grid.
std::string NumbersTable(const JointLog& samples,
                         const nlohmann::json& excitation) {
  std::ostringstream out;
  auto row = [&](const std::string& name, const std::string& value,
                 const std::string& unit) {
    out << "<tr><th>" << HtmlEscape(name) << "</th><td>" << value << "</td><td>"
        << unit << "</td></tr>";
  };
  out << "<table class='numbers'>";
  row("period", FormatNumber("%.6g", excitation.at("period").get<double>()), "s");
  row("rate", FormatNumber("%.6g", excitation.at("rate").get<double>()), "Hz");
  row("rows", std::to_string(samples.num_samples()), "");
  if (excitation.contains("criterion")) {
    row("criterion", HtmlEscape(excitation["criterion"].get<std::string>()), "");
  }
  const nlohmann::json quality = excitation.value("quality", nlohmann::json());
  if (quality.contains("condition_number")) {
    row("condition number",
        FormatNumber("%.4g", quality["condition_number"].get<double>()),
        HtmlEscape(quality.value("condition_number_scaling", "")));
  }
  const std::map<std::string, std::string> units = {
      {"q", "rad (m)"}, {"qd", "rad/s (m/s)"}, {"qdd", "rad/s&sup2; (m/s&sup2;)"},
      {"tau", "N m (N)"}, {"floor", "m"}, {"box", "m"}, {"self_collision", "m"}};
  for (const auto& [key, value] : excitation.at("margins_dense_grid").items()) {
    const auto unit = units.find(key);
    row("margin: " + key,
        value.is_number() ? FormatNumber("%.4g", value.get<double>())
                          : std::string("none"),
        (unit != units.end() ? unit->second + ", " : std::string()) +
            "smallest on a grid 10&times; denser than the rows");
  }
  out << "</table>";
  return out.str();
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:20px}"
    ".row{display:flex;flex-wrap:wrap;gap:4px}"
    "td,th{padding:2px 8px;text-align:right}"
    "table.numbers th{text-align:left}table.numbers td:last-child"
    "{text-align:left;color:#666}"
    "#scene{position:relative;max-width:1000px}"
    "#scene-canvas{width:100%;height:520px;border:1px solid #ccc}"
    "#scene-controls{display:flex;gap:10px;align-items:center;margin:4px 0}"
    "#scene-slider{flex:1}"
    "#scene-hover{position:absolute;display:none;background:#fffd;"
    "padding:2px 6px;border:1px solid #999;font-size:12px;pointer-events:none}"
    "body.scene-only{margin:0}body.scene-only>*:not(#scene){display:none}"
    "body.scene-only #scene{max-width:none}"
    "body.scene-only #scene-canvas{height:calc(100vh - 64px);border:0}";

}  // namespace

std::string ExcitationPreviewHtml(const RobotModel& model,
                                  const ExcitationOptions& design,
                                  const JointLog& samples,
                                  const nlohmann::json& excitation) {
  const nlohmann::json data = PreviewData(model, design, samples, excitation);
  const std::string embedded = JsonForScript(data);
  std::ostringstream out;
  out << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>"
      << HtmlEscape(model.name()) << " excitation preview</title><style>"
      << kStyle << "</style></head><body>"
      << "<h1>" << HtmlEscape(model.name()) << ": excitation trajectory</h1>"
      << NumbersTable(samples, excitation)
      << "<h2>The arm along the trajectory</h2><div id='scene'>"
      << "<div id='scene-canvas'></div><div id='scene-hover'></div>"
      << "<div id='scene-controls'><button id='scene-play'>play</button>"
      << "<input type='range' id='scene-slider'><span id='scene-time'></span>"
      << "<label>speed <select id='scene-speed'><option>0.1</option>"
      << "<option>0.25</option><option>0.5</option>"
      << "<option selected>1</option><option>2</option></select></label></div>"
      << "<div id='scene-closest'></div><div id='scene-missing'></div>"
      << "<p>Collision shapes in their links' colours; drag to orbit, wheel "
         "to zoom, hover for a link's name. The flange's path in blue"
      << (design.workspace.floor ? ", the floor's grid" : "")
      << (design.workspace.box ? ", the box in red" : "")
      << ".</p><pre id='scene-readback' hidden></pre></div>"
      << "<h2>Joints (limits dashed)</h2><div id='joints'></div>"
      << "<h2>Paths (world frame, equal scales)</h2><div id='path' class='row'></div>"
      << (design.workspace.self_collision
              ? "<h2>Self-collision: the closest link pairs (capsule surfaces "
                "over time; the meshes' smallest distance on the dense grid "
                "in each title)</h2>"
              : "")
      << "<div id='links' class='row'></div>"
      << "<script type='application/json' id='data'>" << embedded
      << "</script><script>" << PreviewSceneScript() << "</script><script>"
      << PreviewPlotsScript() << "</script></body></html>\n";
  return out.str();
}

}  // namespace ident
