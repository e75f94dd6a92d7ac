#include "tasks/excitation_run.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

#include "excitation/rest_to_rest_move.h"
#include "ident/support/error.h"
#include "reports/robot_inspection.h"

namespace ident {
namespace {

// Samples per period beyond which a trajectory is refused: ten million
// rows are 2 GB of CSV for a 7-joint arm.
constexpr double kMaxSamplesPerPeriod = 1e7;

void CheckSampling(const RobotModel& model,
                   const BaseParameters& base,
                   const ExcitationRequest& r) {
  const double period = r.design.period, rate = r.rate;
  const int harmonics = r.design.harmonics;
  IDENT_THROW_UNLESS(period > 0 && std::isfinite(period),
                     "--period: expected a positive, finite time [s], got ",
                     period);
  IDENT_THROW_UNLESS(rate > 0 && std::isfinite(rate),
                     "--rate: expected a positive, finite rate [Hz], got ",
                     rate);
  IDENT_THROW_UNLESS(period * rate <= kMaxSamplesPerPeriod,
                     "--period/--rate: expected at most ",
                     kMaxSamplesPerPeriod,
                     " samples per period, got ",
                     period * rate);
  // The highest harmonic must be sampled: below the CSV's Nyquist rate.
  IDENT_THROW_UNLESS(harmonics / period < 0.5 * rate,
                     "--harmonics: expected the highest harmonic (",
                     harmonics,
                     " / --period ",
                     period,
                     " s = ",
                     harmonics / period,
                     " Hz) below the Nyquist frequency of the CSV (--rate ",
                     rate,
                     " Hz / 2)");
  // Each sample gives n equations: the period must hold enough of them.
  const double needed =
      std::ceil(static_cast<double>(base.rank) / model.num_joints());
  IDENT_THROW_UNLESS(std::floor(period * rate) + 1 >= needed,
                     "--period/--rate: expected at least ",
                     needed,
                     " samples per period to determine the ",
                     base.rank,
                     " base parameters, got ",
                     std::floor(period * rate) + 1);
  const Eigen::VectorXd& start = r.design.start;
  IDENT_THROW_UNLESS(start.size() == 0 || start.size() == model.num_joints(),
                     "--start: expected ",
                     model.num_joints(),
                     " comma-separated joint values, got ",
                     start.size());
}

// The smallest torque and workspace margins over the rows of a log (for
// the moves from and to home, whose rows are 10x denser than the CSV's).
struct RowMargins {
  double tau = std::numeric_limits<double>::infinity();
  WorkspaceMargins workspace;
};
RowMargins MarginsOverRows(const RobotModel& model,
                           const ExcitationOptions& design,
                           const JointLog& rows) {
  RowMargins m;
  InverseDynamicsWorkspace ws(model);
  for (Eigen::Index k = 0; k < rows.num_samples(); ++k) {
    const Eigen::VectorXd q = rows.q.row(k).transpose();
    m.tau = std::min(m.tau, TorqueMarginAt(model, design, q,
                                           rows.qd.row(k).transpose(),
                                           rows.qdd.row(k).transpose(), &ws));
    m.workspace = Smallest(m.workspace,
                           WorkspaceMarginsAt(model, design.workspace, q));
  }
  return m;
}

// Prepends a quintic move from home to the trajectory's start and appends
// one back, each as short as the velocity and acceleration limits allow
// (95 %), lengthened while it breaks a torque limit.
void AddMovesFromHome(const RobotModel& model,
                      const ExcitationRequest& request,
                      ExcitationRun* run) {
  const int n = model.num_joints();
  const Eigen::VectorXd& home = request.home;
  IDENT_THROW_UNLESS(home.size() == n, "--home: expected ", n,
                     " comma-separated joint values, got ", home.size());
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = model.joint(i).limits;
    IDENT_THROW_UNLESS(home(i) >= l.q_min && home(i) <= l.q_max,
                       "--home: joint '", model.joint(i).name,
                       "' expected inside its position limits [", l.q_min,
                       ", ", l.q_max, "], got ", home(i));
  }
  const JointLog& excitation = run->samples;
  const Eigen::Index N = excitation.num_samples();
  const Eigen::VectorXd start = excitation.q.row(0).transpose();
  const Eigen::VectorXd end = excitation.q.row(N - 1).transpose();
  const double rate = request.rate;
  double T = QuinticDuration(model, home, start, rate, 0.95);
  nlohmann::json& j = run->json;
  j["home"] = ToJson(home);
  if (T == 0) {  // home is the start: nothing to add
    j["moves_from_home"] = {{"duration", 0.0},
                            {"excitation_from", 0.0},
                            {"excitation_to", excitation.t(N - 1)}};
    return;
  }
  RowMargins margins;
  for (int attempt = 0;; ++attempt) {
    const RowMargins to = MarginsOverRows(
        model, request.design, QuinticMove(home, start, T, 10 * rate, true));
    const RowMargins back = MarginsOverRows(
        model, request.design, QuinticMove(end, home, T, 10 * rate, true));
    margins.tau = std::min(to.tau, back.tau);
    margins.workspace = Smallest(to.workspace, back.workspace);
    if (margins.tau >= 0 || attempt == 10) break;
    T = std::ceil(1.25 * T * rate) / rate;
  }
  IDENT_THROW_UNLESS(
      margins.tau >= 0 && margins.workspace.Holds(),
      "--home: the move between home and the trajectory's start breaks a "
      "limit (margins tau ", margins.tau, " N m, floor ",
      margins.workspace.floor, " m, box ", margins.workspace.box,
      " m, self-collision ", margins.workspace.self_collision,
      " m); nothing written");
  const JointLog approach = QuinticMove(home, start, T, rate, false);
  const JointLog leave = QuinticMove(end, home, T, rate, true);
  const Eigen::Index A = approach.num_samples(), B = leave.num_samples() - 1;
  JointLog all = JointLog::Trajectory(A + N + B, n);
  auto put = [&](const JointLog& part, Eigen::Index from, Eigen::Index count,
                 Eigen::Index at) {
    for (Eigen::Index k = 0; k < count; ++k) {
      all.t(at + k) = static_cast<double>(at + k) / rate;
      all.q.row(at + k) = part.q.row(from + k);
      all.qd.row(at + k) = part.qd.row(from + k);
      all.qdd.row(at + k) = part.qdd.row(from + k);
    }
  };
  put(approach, 0, A, 0);
  put(excitation, 0, N, A);
  put(leave, 1, B, A + N);  // its first row is the excitation's last
  run->samples = std::move(all);
  j["moves_from_home"] = {
      {"duration", T},
      {"excitation_from", static_cast<double>(A) / rate},
      {"excitation_to", static_cast<double>(A + N - 1) / rate},
      {"margins", {{"tau", std::isfinite(margins.tau)
                               ? nlohmann::json(margins.tau)
                               : nlohmann::json(nullptr)}}},
      {"profile", "quintic, at rest at both ends, within 95 % of the qd "
                  "and qdd limits"}};
  if (request.design.workspace.floor) {
    j["moves_from_home"]["margins"]["floor"] = margins.workspace.floor;
  }
  if (request.design.workspace.box) {
    j["moves_from_home"]["margins"]["box"] = margins.workspace.box;
  }
  if (request.design.workspace.self_collision) {
    j["moves_from_home"]["margins"]["self_collision"] =
        margins.workspace.self_collision;
  }
}

// The options that set the limits `run` breaks, so that an error names
// what to change: "--floor; --torque-margin, --ignore-torque-limits".
std::string OptionsOfBrokenLimits(const ExcitationRun& run,
                                  const ExcitationRequest& request) {
  std::vector<std::string> options;
  if (run.margins.qd < 0) options.push_back("--velocity-scale");
  if (run.margins.qdd < 0) options.push_back("--acceleration-scale");
  const WorkspaceMargins& w = run.workspace_margins;
  if (w.floor < 0) {
    options.push_back(request.floor_source == "--floor" ? "--floor"
                                                        : "--no-floor");
  }
  if (w.box < 0) options.push_back("--box");
  if (w.self_collision < 0) options.push_back("--link-distance, --allow-pair");
  if (run.torque_margin < 0) {
    options.push_back("--torque-margin, --ignore-torque-limits");
  }
  if (options.empty()) options.push_back("--start, --seed");
  std::string text;
  for (const std::string& o : options) text += (text.empty() ? "" : "; ") + o;
  return text;
}

// The dense grid's margins of `run.trajectory` and, with self-collision,
// the true shapes' distances per pair (the self-collision margin theirs).
void MeasureOnDenseGrid(const RobotModel& model,
                       const ExcitationOptions& design,
                       int dense,
                       ExcitationRun* out) {
  ExcitationRun& run = *out;
  run.margins = CheckLimits(model, run.trajectory, dense);
  run.workspace_margins =
      CheckWorkspace(model, design.workspace, run.trajectory, dense);
  run.torque_margin = TorqueMargin(model, design, run.trajectory, dense);
  if (design.workspace.self_collision) {
    // The design keeps capsules apart; what must hold is the distance of
    // the shapes they bound (a mesh's hull), checked here on the dense
    // grid.
    const SelfCollisionLimits& sc = *design.workspace.self_collision;
    run.pair_distances =
        PairDistancesOverTrajectory(model, sc, run.trajectory, dense);
    run.workspace_margins.self_collision =
        std::numeric_limits<double>::infinity();
    for (const PairDistanceOverTrajectory& p : run.pair_distances) {
      if (p.always_touching) continue;
      if (p.shapes - sc.min_distance < run.workspace_margins.self_collision) {
        run.workspace_margins.self_collision = p.shapes - sc.min_distance;
        run.workspace_margins.closest_bodies = p.bodies;
        run.closest_links = {model.body_name(p.bodies.first),
                             model.body_name(p.bodies.second)};
      }
    }
  }
}

// The JSON of a run beside its CSV: coefficients, margins, constraints.
nlohmann::json DesignJson(const RobotModel& model,
                          const ExcitationRequest& request,
                          const ExcitationOptions& design,
                          const ExcitationRun& run) {
  const LimitMargins& margins = run.margins;
  const FourierTrajectory& t = run.trajectory;
  nlohmann::json j;
  j["model"] = model.name();
  j["omega_f"] = t.omega_f;
  j["period"] = t.period();
  if (!run.period_note.empty()) {
    j["period_requested"] = request.design.period;
    j["period_note"] = run.period_note;
  }
  j["rate"] = request.rate;
  j["seed"] = design.seed;
  {
    Eigen::VectorXd q(model.num_joints()), qd(q.size()), qdd(q.size());
    t.Evaluate(0.0, q, qd, qdd);
    j["start"] = ToJson(q);
  }
  j["optimised"] = !request.random;
  j["criterion"] =
      request.random ? "none (random)"
      : design.criterion == ExcitationCriterion::kLogDet
          ? "-log det of the unit-column base regressor"
          : "log condition number of the unit-column base regressor";
  j["q0"] = ToJson(t.q0);
  j["a"] = ToJson(t.a);
  j["b"] = ToJson(t.b);
  j["margins_dense_grid"] = {
      {"q", margins.q}, {"qd", margins.qd}, {"qdd", margins.qdd}};
  if (design.workspace.floor) {
    j["margins_dense_grid"]["floor"] = run.workspace_margins.floor;
    j["workspace"]["floor"] = *design.workspace.floor;
    if (!request.floor_source.empty()) {
      j["workspace"]["floor_source"] = request.floor_source;
    }
  }
  if (design.workspace.box) {
    j["margins_dense_grid"]["box"] = run.workspace_margins.box;
    const Eigen::VectorXd low = design.workspace.box->min();
    const Eigen::VectorXd high = design.workspace.box->max();
    j["workspace"]["box"] = {{"min", ToJson(low)}, {"max", ToJson(high)}};
  }
  if (design.workspace.self_collision) {
    const SelfCollisionLimits& sc = *design.workspace.self_collision;
    // +inf when every pair was left out: no pair to keep apart.
    j["margins_dense_grid"]["self_collision"] =
        std::isfinite(run.workspace_margins.self_collision)
            ? nlohmann::json(run.workspace_margins.self_collision)
            : nlohmann::json(nullptr);
    // Bodies by number and, for the reader, by link name.
    auto name = [&](int body) { return model.body_name(body); };
    nlohmann::json pairs = nlohmann::json::array();
    nlohmann::json link_pairs = nlohmann::json::array();
    for (const auto& [a, b] : BodyPairs(sc)) {
      pairs.push_back({a, b});
      link_pairs.push_back({name(a), name(b)});
    }
    nlohmann::json touching = nlohmann::json::array();
    for (const auto& [a, b] : sc.always_touching) touching.push_back({a, b});
    // The smallest distance per pair on the dense grid, closest first.
    std::vector<PairDistanceOverTrajectory> sorted = run.pair_distances;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const auto& x, const auto& y) {
                       return x.shapes < y.shapes;
                     });
    nlohmann::json distances = nlohmann::json::array();
    auto finite = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    for (const PairDistanceOverTrajectory& p : sorted) {
      distances.push_back({{"links", {name(p.bodies.first), name(p.bodies.second)}},
                           {"bodies", {p.bodies.first, p.bodies.second}},
                           {"distance", finite(p.shapes)},
                           {"capsule_distance", finite(p.capsules)},
                           {"t", p.t},
                           {"checked", !p.always_touching}});
    }
    j["self_collision"] = {
        {"min_distance", sc.min_distance},
        {"capsules", sc.capsules.size()},
        {"body_pairs", pairs},
        {"link_pairs", link_pairs},
        {"always_touching", touching},
        {"closest", distances},
        {"distance", "between the true shapes (a mesh's convex hull), "
                     "smallest on the dense grid; the design keeps the "
                     "capsules around them min_distance apart"},
        {"bodies", "0 the base, i link i; pairs of bodies that are not "
                   "neighbours, surface to surface"}};
  }
  if (design.workspace.floor || design.workspace.box) {
    j["workspace"]["first_link"] = design.workspace.first_link;
    j["workspace"]["frames"] =
        "link origins from first_link on and the flange, world frame";
  }
  if (std::isfinite(run.torque_margin)) {
    j["margins_dense_grid"]["tau"] = run.torque_margin;
    j["torque_margin_factor"] = design.torque_margin;
  }
  return j;
}

}  // namespace

std::string MarginsText(const ExcitationRun& run,
                        const ExcitationOptions& design) {
  // A limit the model does not give has no margin: said so, not "inf".
  auto margin = [](double value) {
    return std::isfinite(value) ? internal::StrCat(value)
                                : std::string("(no limit)");
  };
  std::string text = internal::StrCat("q ", margin(run.margins.q), ", qd ",
                                      margin(run.margins.qd), ", qdd ",
                                      margin(run.margins.qdd));
  if (design.workspace.floor) {
    text += internal::StrCat(", floor ", run.workspace_margins.floor, " m");
  }
  if (design.workspace.box) {
    text += internal::StrCat(", box ", run.workspace_margins.box, " m");
  }
  if (design.workspace.self_collision) {
    text += internal::StrCat(", self-collision ",
                             run.workspace_margins.self_collision, " m");
    if (!run.closest_links.first.empty() &&
        run.workspace_margins.self_collision < 0) {
      text += internal::StrCat(" between '", run.closest_links.first,
                               "' and '", run.closest_links.second, "'");
    }
  }
  if (std::isfinite(run.torque_margin)) {
    text += internal::StrCat(", tau ", run.torque_margin, " N m");
  }
  return text;
}

nlohmann::json QualityJson(const TrajectoryQuality& q) {
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"condition_number", finite(q.condition_number)},
          {"condition_number_scaling",
           "base regressor over the samples, columns scaled to unit norm"},
          {"log_det", finite(q.log_det)},
          {"margins",
           {{"q", finite(q.q_margin)},
            {"qd", finite(q.qd_margin)},
            {"qdd", finite(q.qdd_margin)},
            {"tau", finite(q.tau_margin)}}},
          {"samples", q.samples}};
}

void RefuseUndetermined(const std::string& what,
                        const BaseParameters& base,
                        const TrajectoryQuality& quality) {
  if (quality.undetermined.empty()) return;
  std::string names;
  for (const int k : quality.undetermined) {
    names += (names.empty() ? "" : "; ") + base.combinations[k];
  }
  internal::ThrowInputError(
      what + ": the trajectory does not excite the robot enough to "
             "determine " +
      std::to_string(quality.undetermined.size()) + " base parameters (" +
      std::to_string(quality.samples) + " samples): " + names);
}

ExcitationRun RunExcitation(const RobotModel& model,
                            const BaseParameters& base,
                            const ExcitationRequest& request,
                            const std::string& model_label,
                            const std::string& output_label,
                            const ExcitationProgress& progress) {
  CheckSampling(model, base, request);
  CheckExcitationOptions(model, request.design);
  ExcitationRun run;
  // The CSV ends at rest (qd = qdd = 0) only if its last row falls on the
  // period, t = k / rate: so the period becomes a whole number of samples,
  // the nearest, before the design.
  ExcitationRequest rounded = request;
  const double samples = request.design.period * request.rate;
  const double whole = std::max(1.0, std::round(samples));
  if (std::abs(samples - whole) > 1e-9 * whole) {
    rounded.design.period = whole / request.rate;
    CheckSampling(model, base, rounded);
    run.period_note = internal::StrCat(
        std::setprecision(10), "--period ", request.design.period, " s is ", samples,
        " samples at ", request.rate, " Hz: rounded to ", whole,
        " samples, ", rounded.design.period,
        " s, so that the last row is at rest");
  }
  const ExcitationOptions& design = rounded.design;
  // Limits on a grid 10x denser than the exported one (at most two
  // million states: past that the CSV's own grid is already dense).
  const double rows = design.period * request.rate;
  const int dense =
      static_cast<int>(std::max(rows, std::min(10 * rows, 2e6)));
  std::string infeasible;  // why no design ended inside the limits
  if (request.random) {
    // Random within q, qd, qdd; then shrunk into the workspace and torque
    // limits, which the draw does not know.
    run.trajectory = RandomFeasibleTrajectory(model,
                                              design.harmonics,
                                              2 * M_PI / design.period,
                                              design.seed,
                                              design.start);
    ShrinkIntoLimits(model, design, dense, &run.trajectory);
  } else {
    try {
      run.trajectory = DesignExcitation(model, design, progress).trajectory;
    } catch (const InfeasibleExcitation& e) {
      // Measured and described as a design would be, for a closer look.
      infeasible = e.what();
      run.trajectory = e.closest;
    }
  }
  MeasureOnDenseGrid(model, design, dense, &run);
  if (!infeasible.empty()) {
    nlohmann::json j = DesignJson(model, request, design, run);
    j["feasible"] = false;
    j["infeasible"] = {{"reason", infeasible}};
    throw InfeasibleExcitationRun(
        internal::StrCat(model_label, ": ", infeasible), std::move(j));
  }
  const LimitMargins& margins = run.margins;
  IDENT_THROW_UNLESS(margins.Holds() && run.workspace_margins.Holds() &&
                         run.torque_margin >= 0,
                     model_label,
                     ": the trajectory breaks a limit on the dense grid "
                     "(margins ",
                     MarginsText(run, design),
                     "); nothing written; the options of the broken limits: ",
                     OptionsOfBrokenLimits(run, request),
                     request.random && !run.workspace_margins.Holds()
                         ? " (a random draw knows the joint limits only: "
                           "design one without --random, or lift the floor "
                           "with --no-floor)"
                         : "");
  run.json = DesignJson(model, request, design, run);
  const FourierTrajectory& t = run.trajectory;
  run.samples = t.Sample(request.rate);
  const TrajectoryQuality quality =
      EvaluateTrajectory(model, base, run.samples);
  RefuseUndetermined(output_label, base, quality);
  run.json["quality"] = QualityJson(quality);
  if (request.home.size() != 0) AddMovesFromHome(model, request, &run);
  return run;
}

}  // namespace ident
