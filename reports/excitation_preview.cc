#include "reports/excitation_preview.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "reports/html_text.h"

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
  return data;
}

// Draws every plot from the embedded data. Each <svg class='plot'> gets
// data-series, data-x0/x1/y0/y1 (axis ranges) and data-left/top/width/height
// (the plot area in pixels), so the drawn points can be mapped back.
constexpr const char* kScript = R"JS(
(function () {
  const data = JSON.parse(document.getElementById('data').textContent);
  const ns = 'http://www.w3.org/2000/svg';
  const W = 460, H = 170, L = 56, R = 8, T = 20, B = 20;
  function el(name, attrs, parent) {
    const e = document.createElementNS(ns, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function plot(container, title, series, xs, ys, lines, rects, equal) {
    let x0 = Math.min(...xs), x1 = Math.max(...xs);
    let y0 = Math.min(...ys), y1 = Math.max(...ys);
    for (const v of lines) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
    for (const r of rects) {
      x0 = Math.min(x0, r[0]); x1 = Math.max(x1, r[2]);
      y0 = Math.min(y0, r[1]); y1 = Math.max(y1, r[3]);
    }
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) y1 = y0 + 1;
    const w = W - L - R, h = H - T - B;
    if (equal) {  // the same metres per pixel on both axes
      const s = Math.max((x1 - x0) / w, (y1 - y0) / h);
      const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      x0 = cx - s * w / 2; x1 = cx + s * w / 2;
      y0 = cy - s * h / 2; y1 = cy + s * h / 2;
    }
    const px = v => L + (v - x0) / (x1 - x0) * w;
    const py = v => T + (y1 - v) / (y1 - y0) * h;
    const svg = el('svg', {width: W, height: H, class: 'plot',
      'data-series': series, 'data-x0': x0, 'data-x1': x1, 'data-y0': y0,
      'data-y1': y1, 'data-left': L, 'data-top': T, 'data-width': w,
      'data-height': h}, container);
    el('rect', {x: L, y: T, width: w, height: h, fill: 'none',
                stroke: '#999'}, svg);
    el('text', {x: L, y: 14, 'font-size': 12}, svg).textContent = title;
    el('text', {x: 2, y: T + 10, 'font-size': 10}, svg).textContent =
        y1.toPrecision(3);
    el('text', {x: 2, y: T + h, 'font-size': 10}, svg).textContent =
        y0.toPrecision(3);
    for (const v of lines) {
      el('line', {x1: L, x2: L + w, y1: py(v), y2: py(v), stroke: '#d62728',
                  'stroke-dasharray': '4 3', class: 'limit'}, svg);
    }
    for (const r of rects) {
      el('rect', {x: px(r[0]), y: py(r[3]), width: px(r[2]) - px(r[0]),
                  height: py(r[1]) - py(r[3]), fill: 'none',
                  stroke: '#d62728', 'stroke-dasharray': '4 3',
                  class: 'limit'}, svg);
    }
    let points = '';
    for (let k = 0; k < xs.length; ++k) {
      points += px(xs[k]).toFixed(3) + ',' + py(ys[k]).toFixed(3) + ' ';
    }
    el('polyline', {points: points, fill: 'none', stroke: '#1f77b4',
                    'stroke-width': 1}, svg);
  }
  const joints = document.getElementById('joints');
  data.joints.forEach((j, i) => {
    const row = document.createElement('div');
    row.className = 'row';
    joints.appendChild(row);
    const n = i + 1, lim = j.limits;
    const sym = v => (v === null ? [] : [-v, v]);
    plot(row, j.name + ': q [rad or m]', 'q' + n, data.t, j.q,
         lim.q.filter(v => v !== null), [], false);
    plot(row, j.name + ': qd', 'qd' + n, data.t, j.qd, sym(lim.qd), [], false);
    plot(row, j.name + ': qdd', 'qdd' + n, data.t, j.qdd, sym(lim.qdd), [],
         false);
    if (j.tau) {
      plot(row, j.name + ': tau [N m], nominal parameters', 'tau' + n, data.t,
           j.tau, sym(lim.tau), [], false);
    }
  });
  const path = document.getElementById('path');
  const f = data.flange;
  const box = data.box;
  plot(path, 'flange from above: y over x [m]', 'flange_xy', f.x, f.y, [],
       box ? [[box.min[0], box.min[1], box.max[0], box.max[1]]] : [], true);
  plot(path, 'flange from the side: z over x [m], floor dashed', 'flange_xz',
       f.x, f.z, data.floor === undefined ? [] : [data.floor],
       box ? [[box.min[0], box.min[2], box.max[0], box.max[2]]] : [], true);
  // A tree's other leaves, each as the flange.
  data.tips.forEach(tip => {
    plot(path, tip.link + ' from above: y over x [m]', 'tip' + tip.joint + '_xy',
         tip.x, tip.y, [],
         box ? [[box.min[0], box.min[1], box.max[0], box.max[1]]] : [], true);
    plot(path, tip.link + ' from the side: z over x [m], floor dashed',
         'tip' + tip.joint + '_xz', tip.x, tip.z,
         data.floor === undefined ? [] : [data.floor],
         box ? [[box.min[0], box.min[2], box.max[0], box.max[2]]] : [], true);
  });
  const links = document.getElementById('links');
  (data.link_pairs || []).forEach(p => {
    const [a, b] = p.bodies;
    const shapes = p.shape_distance === undefined || p.shape_distance === null
        ? '' : ' (meshes at least ' + p.shape_distance.toFixed(4) + ')';
    plot(links, p.links[0] + ' to ' + p.links[1] + ': capsules [m]' + shapes,
         'link_distance_' + a + '_' + b, data.t, p.distance,
         [data.min_link_distance], [], false);
  });
  document.body.setAttribute('data-rendered', 'yes');
})();
)JS";

}  // namespace

std::string ExcitationPreviewHtml(const RobotModel& model,
                                  const ExcitationOptions& design,
                                  const JointLog& samples,
                                  const nlohmann::json& excitation) {
  const nlohmann::json data = PreviewData(model, design, samples, excitation);
  // "</" must not end the script element early.
  std::string embedded = data.dump();
  for (std::size_t at = 0; (at = embedded.find("</", at)) != std::string::npos;
       at += 3) {
    embedded.replace(at, 2, "<\\/");
  }
  std::ostringstream out;
  const nlohmann::json& m = excitation.at("margins_dense_grid");
  out << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>"
      << HtmlEscape(model.name()) << " excitation preview</title>"
      << "<style>body{font-family:sans-serif;margin:20px}"
      << ".row{display:flex;flex-wrap:wrap;gap:4px}"
      << "td,th{padding:2px 8px;text-align:right}</style></head><body>"
      << "<h1>" << HtmlEscape(model.name()) << ": excitation trajectory</h1>"
      << "<p>Period " << FormatNumber("%.6g", excitation.at("period").get<double>())
      << " s, " << samples.num_samples() << " rows at "
      << FormatNumber("%.6g", excitation.at("rate").get<double>())
      << " Hz. Limits dashed. Smallest margins on a grid 10&times; denser "
         "than the rows:</p><table><tr>";
  for (const auto& [key, value] : m.items()) {
    out << "<th>" << HtmlEscape(key) << "</th>";
  }
  out << "</tr><tr>";
  for (const auto& [key, value] : m.items()) {
    out << "<td>"
        << (value.is_number() ? FormatNumber("%.4g", value.get<double>())
                              : std::string("none"))
        << "</td>";
  }
  out << "</tr></table>"
      << "<h2>Joints</h2><div id='joints'></div>"
      << "<h2>Flange path (world frame)</h2><div id='path' class='row'></div>"
      << (design.workspace.self_collision
              ? "<h2>Self-collision: the closest link pairs (capsule surfaces "
                "over time; the meshes' smallest distance on the dense grid "
                "in each title)</h2>"
              : "")
      << "<div id='links' class='row'></div>"
      << "<script type='application/json' id='data'>" << embedded
      << "</script><script>" << kScript << "</script></body></html>\n";
  return out.str();
}

}  // namespace ident
