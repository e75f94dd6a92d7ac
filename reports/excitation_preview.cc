#include "reports/excitation_preview.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ident/dynamics/dynamics.h"
#include "ident/dynamics/kinematics.h"
#include "reports/html_text.h"
#include "reports/preview_scene.h"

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

// Draws every plot from the embedded data. Each <svg class='plot'> gets
// data-series, data-x0/x1/y0/y1 (axis ranges) and data-left/top/width/height
// (the plot area in pixels), so the drawn points can be mapped back; each
// axis tick is a <g class='tick'> with its data-axis and data-value.
constexpr const char* kScript = R"JS(
(function () {
  const data = JSON.parse(document.getElementById('data').textContent);
  const ns = 'http://www.w3.org/2000/svg';
  const W = 460, H = 190, L = 60, R = 10, T = 20, B = 34;
  function el(name, attrs, parent) {
    const e = document.createElementNS(ns, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  // Round steps (1, 2 or 5 times a power of ten), about five per axis.
  function ticks(lo, hi) {
    const raw = (hi - lo) / 5;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map(m => m * p).find(s => s >= raw);
    const out = [];
    for (let k = Math.ceil(lo / step); k * step <= hi + 1e-9 * step; ++k) {
      out.push(Number((k * step).toPrecision(12)));
    }
    return out;
  }
  // opt: title, series, xs, ys, lines (horizontal limits), rects (boxes),
  // equal (same units per pixel on both axes), xLabel, yLabel, and
  // fitLines: false to scale to the data alone, drawing only the limit
  // lines that fall inside.
  function plot(container, opt) {
    const {xs, ys} = opt;
    const lines = opt.lines || [], rects = opt.rects || [];
    const fit = opt.fitLines !== false;
    let x0 = Math.min(...xs), x1 = Math.max(...xs);
    let y0 = Math.min(...ys), y1 = Math.max(...ys);
    if (fit) for (const v of lines) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
    for (const r of rects) {
      x0 = Math.min(x0, r[0]); x1 = Math.max(x1, r[2]);
      y0 = Math.min(y0, r[1]); y1 = Math.max(y1, r[3]);
    }
    if (!fit) {  // a margin so that the curve does not touch the frame
      const pad = 0.05 * (y1 - y0);
      y0 -= pad; y1 += pad;
    }
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) { y0 -= 0.5; y1 += 0.5; }
    const w = W - L - R, h = H - T - B;
    if (opt.equal) {  // the same metres per pixel on both axes
      const s = Math.max((x1 - x0) / w, (y1 - y0) / h);
      const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      x0 = cx - s * w / 2; x1 = cx + s * w / 2;
      y0 = cy - s * h / 2; y1 = cy + s * h / 2;
    }
    const px = v => L + (v - x0) / (x1 - x0) * w;
    const py = v => T + (y1 - v) / (y1 - y0) * h;
    const svg = el('svg', {width: W, height: H, class: 'plot',
      'data-series': opt.series, 'data-x0': x0, 'data-x1': x1, 'data-y0': y0,
      'data-y1': y1, 'data-left': L, 'data-top': T, 'data-width': w,
      'data-height': h}, container);
    el('rect', {x: L, y: T, width: w, height: h, fill: 'none',
                stroke: '#999'}, svg);
    el('text', {x: L, y: 14, 'font-size': 12}, svg).textContent = opt.title;
    for (const v of ticks(x0, x1)) {
      const g = el('g', {class: 'tick', 'data-axis': 'x', 'data-value': v}, svg);
      el('line', {x1: px(v), x2: px(v), y1: T + h, y2: T + h + 4,
                  stroke: '#666'}, g);
      el('text', {x: px(v), y: T + h + 14, 'font-size': 10,
                  'text-anchor': 'middle'}, g).textContent = String(v);
    }
    for (const v of ticks(y0, y1)) {
      const g = el('g', {class: 'tick', 'data-axis': 'y', 'data-value': v}, svg);
      el('line', {x1: L - 4, x2: L, y1: py(v), y2: py(v), stroke: '#666'}, g);
      el('text', {x: L - 6, y: py(v) + 3, 'font-size': 10,
                  'text-anchor': 'end'}, g).textContent = String(v);
    }
    el('text', {x: L + w / 2, y: H - 4, 'font-size': 11,
                'text-anchor': 'middle'}, svg).textContent = opt.xLabel;
    el('text', {x: 10, y: T + h / 2, 'font-size': 11, 'text-anchor': 'middle',
                transform: 'rotate(-90 10 ' + (T + h / 2) + ')'},
       svg).textContent = opt.yLabel;
    for (const v of lines) {
      if (v < y0 || v > y1) continue;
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
  const t = data.t;
  data.joints.forEach((j, i) => {
    const row = document.createElement('div');
    row.className = 'row';
    joints.appendChild(row);
    const n = i + 1, lim = j.limits, unit = j.prismatic ? 'm' : 'rad';
    const sym = v => (v === null ? [] : [-v, v]);
    const time = {xs: t, xLabel: 't [s]'};
    plot(row, {...time, title: j.name + ': position', series: 'q' + n,
               ys: j.q, yLabel: 'q [' + unit + ']',
               lines: lim.q.filter(v => v !== null)});
    plot(row, {...time, title: j.name + ': velocity', series: 'qd' + n,
               ys: j.qd, yLabel: 'qd [' + unit + '/s]', lines: sym(lim.qd)});
    plot(row, {...time, title: j.name + ': acceleration', series: 'qdd' + n,
               ys: j.qdd, yLabel: 'qdd [' + unit + '/s\u00b2]',
               lines: sym(lim.qdd)});
    if (j.tau) {
      const off = lim.tau !== null && Math.max(...j.tau.map(Math.abs)) < lim.tau;
      plot(row, {...time, series: 'tau' + n, ys: j.tau,
                 title: j.name + ': nominal torque' +
                     (lim.tau === null ? '' : ' (limit \u00b1' +
                      lim.tau.toPrecision(3) + (off ? ', off the scale)' : ')')),
                 yLabel: j.prismatic ? 'force [N]' : 'tau [N m]',
                 lines: sym(lim.tau), fitLines: false});
    }
  });
  const path = document.getElementById('path');
  const box = data.box;
  const floor = data.floor === undefined ? [] : [data.floor];
  // A path seen from above and from the side, the box and floor with it.
  function views(name, series, p) {
    plot(path, {title: name + ' from above', series: series + '_xy',
                xs: p.x, ys: p.y, xLabel: 'x [m]', yLabel: 'y [m]',
                rects: box ? [[box.min[0], box.min[1], box.max[0], box.max[1]]] : [],
                equal: true});
    plot(path, {title: name + ' from the side, floor dashed',
                series: series + '_xz', xs: p.x, ys: p.z, xLabel: 'x [m]',
                yLabel: 'z [m]', lines: floor,
                rects: box ? [[box.min[0], box.min[2], box.max[0], box.max[2]]] : [],
                equal: true});
  }
  views('flange', 'flange', data.flange);
  // A tree's other leaves, each as the flange.
  data.tips.forEach(tip => views(tip.link, 'tip' + tip.joint, tip));
  const links = document.getElementById('links');
  (data.link_pairs || []).forEach(p => {
    const [a, b] = p.bodies;
    const shapes = p.shape_distance === undefined || p.shape_distance === null
        ? '' : ' (meshes at least ' + p.shape_distance.toFixed(4) + ' m)';
    plot(links, {title: p.links[0] + ' to ' + p.links[1] + shapes,
                 series: 'link_distance_' + a + '_' + b, xs: t, ys: p.distance,
                 xLabel: 't [s]', yLabel: 'capsules apart [m]',
                 lines: [data.min_link_distance]});
  });
  document.body.setAttribute('data-rendered', 'yes');
})();
)JS";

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
  // "</" must not end the script element early.
  std::string embedded = data.dump();
  for (std::size_t at = 0; (at = embedded.find("</", at)) != std::string::npos;
       at += 3) {
    embedded.replace(at, 2, "<\\/");
  }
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
      << kScript << "</script></body></html>\n";
  return out.str();
}

}  // namespace ident
