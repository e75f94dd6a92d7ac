#include "reports/identification_report.h"

#include <cmath>
#include <sstream>

#include "reports/html_text.h"
#include "reports/robot_inspection.h"
#include "reports/web_scripts.h"

namespace ident {
namespace {

// "relative error X (<baseline> Y)", or why the fit is not to be trusted.
std::string FitOutcome(const nlohmann::json& fit,
                       double baseline_error,
                       const std::string& baseline) {
  std::ostringstream out;
  out << "relative error "
      << FormatNumber("%.4g", fit["relative_error"].get<double>()) << " (" << baseline
      << " " << FormatNumber("%.4g", baseline_error) << ")";
  if (!fit["converged"].get<bool>()) {
    out << ", DID NOT CONVERGE: " << fit["message"].get<std::string>();
  } else if (fit.contains("all_links_valid") &&
             !fit["all_links_valid"].get<bool>()) {
    out << ", NOT ALL LINKS PHYSICALLY VALID";
  }
  out << "\n";
  return out.str();
}

}  // namespace

std::string UndeterminedMessage(const IdentificationResult& result) {
  std::string names;
  for (const int k : result.undetermined) {
    names += (names.empty() ? "" : "; ") + result.base.combinations[k];
  }
  return "the log does not excite the robot enough to determine " +
         std::to_string(result.undetermined.size()) +
         " base parameters: " + names;
}

namespace {

// Residual RMS over the noise the log's torques show, above which the
// summary says the model does not explain the log.
constexpr double kUnexplainedResidual = 1.5;

// Where samples were not fitted, in time order.
nlohmann::json DroppedJson(const std::vector<DroppedSpan>& spans) {
  nlohmann::json out = nlohmann::json::array();
  for (const DroppedSpan& s : spans) {
    out.push_back({{"reason", DroppedSpanReasonName(s.reason)},
                   {"from", s.from},
                   {"to", s.to},
                   {"samples", s.samples}});
  }
  return out;
}

// The residuals' whiteness per joint: autocorrelation and histogram.
void AddResidualShape(const ResidualCorrelation& c,
                      const IdentificationResult& r,
                      const PreparationOptions& preparation,
                      nlohmann::json* out) {
  nlohmann::json autocorrelation = nlohmann::json::array();
  nlohmann::json counts = nlohmann::json::array();
  for (Eigen::Index j = 0; j < c.autocorrelation.cols(); ++j) {
    autocorrelation.push_back(ToJson(Eigen::VectorXd(c.autocorrelation.col(j))));
    std::vector<int> bins(c.histogram.col(j).data(),
                          c.histogram.col(j).data() + c.histogram.rows());
    counts.push_back(bins);
  }
  (*out)["autocorrelation"] = autocorrelation;
  // One lag is a used row: the grid's step times the decimation (logs
  // identified as streamed have no grid).
  (*out)["lag_step"] =
      !r.logs.empty() && r.logs[0].prepared
          ? nlohmann::json(r.logs[0].clock.sample_period * preparation.decimation)
          : nlohmann::json(nullptr);
  (*out)["histogram"] = {
      {"sigmas", c.histogram_sigmas},
      {"sigma", ToJson(r.joint_sigma)},
      {"counts", counts},
      {"below", std::vector<int>(c.histogram_below.data(),
                                 c.histogram_below.data() + c.histogram_below.size())},
      {"above", std::vector<int>(c.histogram_above.data(),
                                 c.histogram_above.data() + c.histogram_above.size())},
      {"unit", "N m (N): tau - W_b beta, bins over +-sigmas joint_sigma"}};
}

// What preparation did to one log's clock and segments.
nlohmann::json PreparationJson(const LogFigures& log) {
  if (!log.prepared) {
    // Fitted as logged: the clock as recorded, nothing left out.
    return {{"streamed", true},
            {"resampled", false},
            {"median_step", log.clock.median_step},
            {"largest_step", log.clock.largest_step},
            {"gaps", log.clock.gaps},
            {"t_first", log.t_first},
            {"t_last", log.t_last},
            {"dropped", nlohmann::json::array()},
            {"clock_profile",
             {{"t", log.clock.profile_t},
              {"largest_step", log.clock.profile_step}}}};
  }
  return {{"resampled", log.clock.resampled},
          {"median_step", log.clock.median_step},
          {"largest_step", log.clock.largest_step},
          {"sample_period", log.clock.sample_period},
          {"gaps", log.clock.gaps},
          {"segments", log.segments},
          {"dropped_segments", log.dropped_segments},
          {"dropped_samples", log.dropped_samples},
          {"reversal_samples", log.reversal_samples},
          {"margin", log.margin},
          {"margin_from", log.margin_from_filters ? "filters" : "option"},
          {"filter_transients",
           {{"position_filter", log.transients.position_filter},
            {"derivative", log.transients.derivative},
            {"parallel_filter", log.transients.parallel_filter}}},
          {"t_first", log.t_first},
          {"t_last", log.t_last},
          {"dropped", DroppedJson(log.dropped_spans)},
          {"clock_profile",
           {{"t", log.clock.profile_t}, {"largest_step", log.clock.profile_step}}}};
}

}  // namespace

nlohmann::json IdentificationReport(
    const RobotModel& model,
    const std::vector<std::string>& log_paths,
    const IdentificationResult& r,
    const std::optional<ValidationResult>& validation,
    const PreparationOptions& preparation) {
  nlohmann::json j;
  j["model"] = model.name();
  for (int i = 0; i < model.num_joints(); ++i) {
    j["joints"].push_back(model.joint(i).name);
  }
  j["log"] = log_paths.empty() ? std::string() : log_paths[0];
  j["logs"] = nlohmann::json::array();
  bool resampled = false;
  int segments = 0, gaps = 0;
  double largest_step = 0.0;
  Eigen::Index margin = 0;
  bool margin_from_filters = false;
  for (size_t i = 0; i < r.logs.size(); ++i) {
    const LogFigures& log = r.logs[i];
    j["logs"].push_back(
        {{"path", i < log_paths.size() ? log_paths[i] : std::string()},
         {"samples", log.samples},
         {"residual_rms", ToJson(log.residual_rms)},
         {"relative_error", log.relative_error},
         {"preparation", PreparationJson(log)}});
    resampled |= log.prepared && log.clock.resampled;
    segments += log.segments;
    gaps += log.clock.gaps;
    largest_step = std::max(largest_step, log.clock.largest_step);
    if (log.margin >= margin) {
      margin = log.margin;
      margin_from_filters = log.margin_from_filters;
    }
  }
  j["preparation"] = {
      {"cutoff_hz", preparation.cutoff_hz},
      {"torque_cutoff_hz", preparation.torque_cutoff_hz},
      {"decimation", preparation.decimation},
      {"derived_rates", preparation.derive_rates},
      {"resample_rate_hz", preparation.resampling.rate_hz},
      {"max_gap_steps", preparation.resampling.max_gap_steps},
      {"resampled", resampled},
      {"segments", segments},
      {"gaps", gaps},
      {"largest_step", largest_step},
      {"margin", margin},
      {"margin_from", margin_from_filters ? "filters" : "option"}};
  j["samples"] = r.samples;
  j["method"] = r.robust ? RobustLossName(r.robust->loss)
                         : EstimationMethodName(r.method);
  if (r.estimator) {
    j["estimator"] = {
        {"iterations", r.estimator->iterations},
        {"converged", r.estimator->converged},
        {"message", r.estimator->message},
        {"std_source", r.estimator->std_source},
        {"residual_correlation_factor",
         r.estimator->residual_correlation_factor}};
  }
  if (r.robust) {
    // How the robust loss treated the rows: the report says how many it
    // down-weighted (beyond c scales) out of all.
    j["robust"] = {{"loss", RobustLossName(r.robust->loss)},
                   {"tuning_constant", r.robust->tuning},
                   {"scale", ToJson(r.robust->scale)},
                   {"scale_source",
                    "per joint, 1.4826 MAD of the OLS "
                    "residuals unless given"},
                   {"down_weighted_rows", r.robust->down_weighted},
                   {"rows", r.robust->rows},
                   {"iterations", r.robust->iterations},
                   {"std_source", "Ceres covariance at the solution"}};
  }
  j["num_standard_parameters"] = r.base.num_standard_parameters;
  j["rank"] = r.base.rank;
  j["condition_number"] = r.condition_number;
  j["condition_number_scaling"] =
      r.method == EstimationMethod::kOls
          ? "W_b with its columns scaled to unit norm"
          : "weighted W_b with its columns scaled to unit norm";
  nlohmann::json list = nlohmann::json::array();
  for (int k = 0; k < r.base.rank; ++k) {
    nlohmann::json combination = nlohmann::json::object();
    for (int p = 0; p < r.base.num_standard_parameters; ++p) {
      if (r.base.K(k, p) != 0.0)
        combination[r.base.standard_names[p]] = r.base.K(k, p);
    }
    const double value = r.beta(k), std = r.beta_std(k);
    nlohmann::json parameter = {
        {"name", r.base.standard_names[r.base.independent[k]] + "R"},
        {"expression", r.base.combinations[k]},
        {"combination", combination},
        {"value", value},
        {"std", std},
        {"std_percent",
         value != 0.0 ? nlohmann::json(100.0 * std / std::abs(value))
                      : nlohmann::json(nullptr)}};
    if (r.correlation) {
      parameter["std_white"] = r.correlation->white_std(k);
      parameter["std_correlated"] = r.correlation->beta_std(k);
    }
    list.push_back(parameter);
  }
  j["base_parameters"] = list;
  if (r.correlation) {
    // Which std the estimate reports, and why: the residuals' own
    // correlation in time.
    const ResidualCorrelation& c = *r.correlation;
    j["residual_correlation"] = {
        {"lag1", ToJson(c.lag1)},
        {"effective_samples", ToJson(c.effective_samples)},
        {"batch_samples", c.batch},
        {"variance_ratio", c.variance_ratio},
        {"std_used", c.used ? "correlated" : "white"},
        {"std_source",
         c.used ? "batch means of the scores W_b^T e over blocks of "
                  "batch_samples samples (long-run covariance of the "
                  "residuals)"
                : "sigma^2 (W_b^T W_b)^-1, residuals taken as "
                  "uncorrelated (scaled by noise_variance_factor)"}};
    AddResidualShape(c, r, preparation, &j["residual_correlation"]);
  }
  if (r.log_torque_noise.size() == r.residual_rms.size() &&
      r.log_torque_noise.size() > 0) {
    // Residuals far above the noise the torques show against their
    // neighbours are model error: the model does not explain the log.
    nlohmann::json ratios = nlohmann::json::array();
    for (Eigen::Index i = 0; i < r.residual_rms.size(); ++i) {
      const double noise = r.log_torque_noise(i);
      ratios.push_back(noise > 0 ? nlohmann::json(r.residual_rms(i) / noise)
                                 : nlohmann::json(nullptr));
    }
    j["log_torque_noise"] = ToJson(r.log_torque_noise);
    j["residual_over_log_noise"] = ratios;
  }
  if (r.friction) {
    // The friction curves and the base parameters fitted with them.
    const FrictionFit& f = *r.friction;
    nlohmann::json joints = nlohmann::json::array();
    const std::vector<std::string> names =
        FrictionParameterNames(r.friction_model);
    for (Eigen::Index j = 0; j < f.friction.rows(); ++j) {
      nlohmann::json joint = nlohmann::json::object();
      for (size_t k = 0; k < names.size(); ++k) {
        joint[names[k]] = {
            {"value", f.friction(j, k)},
            {"std",
             f.friction_std.size() ? nlohmann::json(f.friction_std(j, k))
                                   : nlohmann::json(nullptr)}};
      }
      joints.push_back(joint);
    }
    nlohmann::json others = nlohmann::json::array();
    for (size_t i = 0; i < f.kept.size(); ++i) {
      others.push_back(
          {{"name", r.base.standard_names[r.base.independent[f.kept[i]]] + "R"},
           {"value", f.beta(i)},
           {"std",
            f.beta_std.size() ? nlohmann::json(f.beta_std(i))
                              : nlohmann::json(nullptr)}});
    }
    j["friction"] = {{"model", FrictionModelName(r.friction_model)},
                     {"converged", f.converged},
                     {"message", f.message},
                     {"joints", joints},
                     {"base_parameters", others},
                     {"relative_error", f.relative_error},
                     {"residual_rms", ToJson(f.residual_rms)},
                     {"std_source", "Ceres covariance at the solution"}};
  }
  if (r.consistent) {
    // The physically consistent estimate: full standard parameters, its
    // base projection, and the cost of consistency in relative error.
    const ConsistentSummary& c = *r.consistent;
    nlohmann::json links = nlohmann::json::array();
    for (Eigen::Index i = 0; i < c.parameters.links.cols(); ++i) {
      links.push_back(ToJson(Eigen::VectorXd(c.parameters.links.col(i))));
    }
    nlohmann::json drive = nlohmann::json::array();
    for (Eigen::Index i = 0; i < c.parameters.drive.cols(); ++i) {
      drive.push_back(ToJson(Eigen::VectorXd(c.parameters.drive.col(i))));
    }
    j["physically_consistent"] = {
        {"converged", c.converged},
        {"all_links_valid", c.all_links_valid},
        {"relative_error", c.relative_error},
        {"unconstrained_relative_error", r.relative_error},
        {"base_values", ToJson(c.beta)},
        {"base_std",
         c.bootstrap ? ToJson(c.beta_std) : nlohmann::json(nullptr)},
        {"standard_std",
         c.bootstrap ? ToJson(c.standard_std) : nlohmann::json(nullptr)},
        {"std_source",
         c.bootstrap
             ? "block bootstrap, " + std::to_string(c.bootstrap) + " refits"
             : std::string("none (use --bootstrap N)")},
        {"links", links},
        {"links_order",
         "m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (inertia "
         "at the link frame origin)"},
        {"drive", drive},
        {"drive_order", "Ia, fv, fc, fo"},
        {"iterations", c.iterations},
        {"message", c.message}};
  }
  j["joint_sigma"] = ToJson(r.joint_sigma);
  j["noise_variance_factor"] = r.noise_variance_factor;
  j["residual_rms"] = ToJson(r.residual_rms);
  j["relative_error"] = r.relative_error;
  j["plot"] = {{"t", ToJson(r.plot_t)},
               {"measured", ToJson(r.plot_measured)},
               {"predicted", ToJson(r.plot_predicted)}};
  if (validation) {
    j["validation"] = {{"samples", validation->samples},
                       {"residual_rms", ToJson(validation->residual_rms)},
                       {"relative_error", validation->relative_error},
                       {"plot",
                        {{"t", ToJson(validation->plot_t)},
                         {"measured", ToJson(validation->plot_measured)},
                         {"predicted", ToJson(validation->plot_predicted)}}}};
  }
  return j;
}

std::string IdentificationSummary(const nlohmann::json& j) {
  std::ostringstream out;
  out << "identify: " << j["model"].get<std::string>() << ", "
      << j["samples"].get<long>() << " samples, "
      << j["method"].get<std::string>() << ": " << j["rank"].get<int>()
      << " base parameters of " << j["num_standard_parameters"].get<int>()
      << ", condition number "
      << FormatNumber("%.4g", j["condition_number"].get<double>())
      << ", relative error "
      << FormatNumber("%.4g", j["relative_error"].get<double>())
      << "\nresidual RMS per joint [N m]:";
  for (const auto& v : j["residual_rms"])
    out << " " << FormatNumber("%.4g", v.get<double>());
  out << "\n";
  if (j.contains("residual_correlation")) {
    const nlohmann::json& c = j["residual_correlation"];
    double lag1 = 0.0, effective = 1e300;
    for (const auto& v : c["lag1"]) lag1 = std::max(lag1, v.get<double>());
    for (const auto& v : c["effective_samples"]) {
      effective = std::min(effective, v.get<double>());
    }
    const double samples = j["samples"].get<double>();
    out << "std: " << c["std_used"].get<std::string>()
        << " (residuals' lag-1 autocorrelation up to "
        << FormatNumber("%.2f", lag1) << ", effective samples "
        << FormatNumber("%.3g", 100.0 * std::min(effective, samples) / samples)
        << " % of " << j["samples"].get<long>()
        << "; batch means over " << c["batch_samples"].get<long>()
        << " samples give " << FormatNumber("%.3g", c["variance_ratio"].get<double>())
        << " times the white-noise variance)\n";
  }
  if (j.contains("residual_over_log_noise")) {
    double worst = 0.0;
    size_t joint = 0;
    for (size_t i = 0; i < j["residual_over_log_noise"].size(); ++i) {
      const nlohmann::json& v = j["residual_over_log_noise"][i];
      if (v.is_number() && v.get<double>() > worst) {
        worst = v.get<double>();
        joint = i + 1;
      }
    }
    if (worst > kUnexplainedResidual) {
      out << "model error: residual RMS " << FormatNumber("%.3g", worst)
          << " times the noise of the log's own torques (joint " << joint
          << "): the model does not explain the log\n";
    }
  }
  // The nonlinear fits are summarised too: a fit that did not converge must
  // be visible without opening the JSON.
  if (j.contains("robust")) {
    const nlohmann::json& r = j["robust"];
    out << r["loss"].get<std::string>() << ": "
        << r["down_weighted_rows"].get<long>() << " of "
        << r["rows"].get<long>() << " rows down-weighted\n";
  }
  if (j.contains("friction")) {
    const nlohmann::json& f = j["friction"];
    out << "friction (" << f["model"].get<std::string>() << "): "
        << FitOutcome(f, j["relative_error"].get<double>(), "linear friction");
  }
  if (j.contains("physically_consistent")) {
    out << "physically consistent: "
        << FitOutcome(j["physically_consistent"],
                      j["relative_error"].get<double>(),
                      "unconstrained");
  }
  const nlohmann::json& p = j["preparation"];
  if (p["resampled"].get<bool>() || p["gaps"].get<int>() > 0) {
    out << "clock: " << (p["resampled"].get<bool>() ? "resampled, " : "")
        << p["segments"].get<int>() << " segments, largest step "
        << FormatNumber("%.4g", p["largest_step"].get<double>()) << " s\n";
  }
  if (p["margin"].get<long>() > 0) {
    out << "margin: " << p["margin"].get<long>()
        << " samples dropped at each end of each segment"
        << (p["margin_from"] == "filters" ? " (the filters' transients)"
                                          : "")
        << "\n";
  }
  if (j["logs"].size() > 1) {
    for (const auto& log : j["logs"]) {
      out << "log " << log["path"].get<std::string>() << ": "
          << log["samples"].get<long>() << " samples, relative error "
          << FormatNumber("%.4g", log["relative_error"].get<double>()) << "\n";
    }
  }
  if (j.contains("validation")) {
    out << "validation: relative error "
        << FormatNumber("%.4g", j["validation"]["relative_error"].get<double>())
        << ", RMS per joint:";
    for (const auto& v : j["validation"]["residual_rms"]) {
      out << " " << FormatNumber("%.4g", v.get<double>());
    }
    out << "\n";
  }
  return out.str();
}

namespace {

constexpr const char* kReportStyle =
    "body{font-family:sans-serif;margin:24px;max-width:1500px}"
    ".row{display:flex;flex-wrap:wrap;gap:4px}"
    "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:"
    "2px 8px;text-align:right}td.l{text-align:left}"
    "#parameters th{cursor:pointer;background:#f4f4f4}";

// The numbers a reader checks first, one row each.
std::string SummaryTable(const nlohmann::json& j) {
  std::ostringstream out;
  auto row = [&](const std::string& name, const std::string& value) {
    out << "<tr><th class='l'>" << name << "</th><td class='l'>" << value
        << "</td></tr>";
  };
  out << "<table class='numbers'>";
  row("log", "<code>" + HtmlEscape(j["log"].get<std::string>()) + "</code>" +
                 (j["logs"].size() > 1
                      ? " and " + std::to_string(j["logs"].size() - 1) + " more"
                      : std::string()));
  row("samples fitted", std::to_string(j["samples"].get<long>()));
  row("method", HtmlEscape(j["method"].get<std::string>()));
  row("base parameters", std::to_string(j["rank"].get<int>()) + " of " +
                             std::to_string(j["num_standard_parameters"].get<int>()));
  row("condition number",
      FormatNumber("%.4g", j["condition_number"].get<double>()) + " (" +
          HtmlEscape(j["condition_number_scaling"].get<std::string>()) + ")");
  row("relative error", FormatNumber("%.4g", j["relative_error"].get<double>()));
  if (j.contains("validation")) {
    row("validation relative error",
        FormatNumber("%.4g", j["validation"]["relative_error"].get<double>()) +
            " over " + std::to_string(j["validation"]["samples"].get<long>()) +
            " samples");
  }
  if (j.contains("residual_correlation")) {
    const nlohmann::json& c = j["residual_correlation"];
    row("std", HtmlEscape(c["std_used"].get<std::string>()) + ": " +
                   HtmlEscape(c["std_source"].get<std::string>()));
  }
  out << "</table>";
  return out.str();
}

// Per log: what its clock was and what preparation left out.
std::string HealthTable(const nlohmann::json& j) {
  std::ostringstream out;
  out << "<table><tr><th>log</th><th>samples fitted</th><th>resampled</th>"
      << "<th>median step [s]</th><th>largest step [s]</th><th>gaps</th>"
      << "<th>segments</th><th>margin (each end)</th><th>reversals left out"
      << "</th><th>short segments' samples</th></tr>";
  for (size_t i = 0; i < j["logs"].size(); ++i) {
    const nlohmann::json& log = j["logs"][i];
    const nlohmann::json& p = log["preparation"];
    out << "<tr><td class='l'>" << i + 1 << ": <code>"
        << HtmlEscape(log["path"].get<std::string>()) << "</code></td><td>"
        << log["samples"].get<long>() << "</td>";
    if (p.contains("streamed")) {
      out << "<td>no (fitted as logged)</td><td>"
          << FormatNumber("%.6g", p["median_step"].get<double>()) << "</td><td>"
          << FormatNumber("%.6g", p["largest_step"].get<double>()) << "</td><td>"
          << p["gaps"].get<int>()
          << "</td><td colspan='4' class='l'>streamed: no filter, margin or "
             "resampling</td></tr>";
      continue;
    }
    out << "<td>" << (p["resampled"].get<bool>() ? "yes" : "no") << "</td><td>"
        << FormatNumber("%.6g", p["median_step"].get<double>()) << "</td><td>"
        << FormatNumber("%.6g", p["largest_step"].get<double>()) << "</td><td>"
        << p["gaps"].get<int>() << "</td><td>" << p["segments"].get<int>()
        << "</td><td>" << p["margin"].get<long>() << " ("
        << HtmlEscape(p["margin_from"].get<std::string>()) << ")</td><td>"
        << p["reversal_samples"].get<long>() << "</td><td>"
        << p["dropped_samples"].get<long>() << "</td></tr>";
  }
  out << "</table>";
  return out.str();
}

}  // namespace

std::string IdentificationHtml(const nlohmann::json& j) {
  const std::string embedded = JsonForScript(j);
  std::ostringstream out;
  const std::string model = HtmlEscape(j["model"].get<std::string>());
  out << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>" << model
      << " identification</title><style>" << kReportStyle
      << "</style></head><body><h1>Identification of " << model << "</h1>"
      << SummaryTable(j)
      << "<h2>The data's health</h2>" << HealthTable(j)
      << "<div id='health'></div>"
      << "<h2>Joints</h2><p>Measured torque against the estimate's "
         "prediction, the residual, its histogram against the noise model "
         "N(0, joint_sigma&sup2;) the weights assume, and its autocorrelation "
         "(white noise stays within &plusmn;1.96/&radic;N)"
      << (j.contains("validation") ? "; the validation log's torques" : "")
      << ".</p><div id='joints'></div>"
      << "<h2>Base parameters</h2><p>Click a column's header to sort.</p>"
      << "<table id='parameters'></table>"
      << "<script type='application/json' id='report'>" << embedded
      << "</script><script>" << ReportPageScript()
      << "</script></body></html>\n";
  return out.str();
}

}  // namespace ident
