#include "reports/payload_report.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "reports/html_text.h"
#include "reports/web_scripts.h"

namespace ident {
namespace {

// null where not determined: a number there would read as an estimate.
nlohmann::json ValueOrNull(bool determined, double value) {
  return determined ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json Vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

std::string FlangeFrame(const RobotModel& model) {
  if (model.payload_frame_name() != "flange") {
    return "the frame of link '" + model.payload_frame_name() +
           "' (--payload-link)";
  }
  return model.tool().isApprox(Eigen::Isometry3d::Identity())
             ? "the last link's frame (the model has no tool frame)"
             : "the model's tool frame";
}

nlohmann::json PropertiesJson(const Vector10d& parameters,
                              const Matrix10d& covariance,
                              const std::array<bool, 10>& determined) {
  const PayloadProperties p =
      DescribePayload(parameters, covariance, determined);
  nlohmann::json j;
  j["mass"] = ValueOrNull(p.mass_determined, p.mass);
  j["mass_std"] = ValueOrNull(p.mass_determined, p.mass_std);
  j["com"] = nlohmann::json::array();
  j["com_std"] = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    j["com"].push_back(ValueOrNull(p.com_determined[k], p.com(k)));
    j["com_std"].push_back(ValueOrNull(p.com_determined[k], p.com_std(k)));
  }
  j["inertia"] = nlohmann::json::array();
  j["inertia_std"] = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) {
    j["inertia"].push_back(ValueOrNull(p.inertia_determined[k], p.inertia(k)));
    j["inertia_std"].push_back(
        ValueOrNull(p.inertia_determined[k], p.inertia_std(k)));
  }
  j["determined"] = nlohmann::json::array();
  j["parameters"] = nlohmann::json::array();
  for (int k = 0; k < 10; ++k) {
    const std::string& name = LinkParameterNames()[k];
    if (determined[k]) j["determined"].push_back(name);
    const double sd = std::sqrt(std::max(covariance(k, k), 0.0));
    j["parameters"].push_back({{"name", name},
                               {"value", ValueOrNull(determined[k],
                                                     parameters(k))},
                               {"std", ValueOrNull(determined[k], sd)},
                               {"determined", determined[k]}});
  }
  return j;
}

}  // namespace

nlohmann::json PayloadReport(const RobotModel& model,
                             const std::string& log_path,
                             const std::string& unloaded_path,
                             bool weighted,
                             const PayloadResult& r) {
  nlohmann::json j;
  j["model"] = model.name();
  j["task"] = "payload";
  j["log"] = log_path;
  if (!unloaded_path.empty()) {
    j["unloaded_log"] = unloaded_path;
    j["unloaded_samples"] = r.unloaded_samples;
    j["position_mismatch_rms"] = r.position_mismatch_rms;
  }
  j["samples"] = r.samples;
  j["method"] = weighted ? "wls" : "ols";
  j["rank"] = r.rank;
  j["condition_number"] =
      std::isfinite(r.condition_number) ? nlohmann::json(r.condition_number)
                                        : nlohmann::json(nullptr);
  j["residual_rms"] = Vector(r.residual_rms);
  j["relative_error"] = r.relative_error;
  j["noise_variance_factor"] = r.noise_variance_factor;
  nlohmann::json payload = PropertiesJson(r.parameters, r.covariance,
                                          r.determined);
  payload["frame"] = FlangeFrame(model);
  j["payload"] = payload;
  if (r.consistent) {
    std::array<bool, 10> all;
    all.fill(true);
    nlohmann::json c =
        PropertiesJson(r.consistent->parameters, Matrix10d::Zero(), all);
    c.erase("mass_std");
    c.erase("com_std");
    c.erase("inertia_std");
    c.erase("determined");
    for (auto& p : c["parameters"]) p.erase("std");
    c["converged"] = r.consistent->converged;
    c["message"] = r.consistent->message;
    c["physically_valid"] = IsPhysicallyValid(r.consistent->parameters);
    c["relative_error"] = r.consistent->relative_error;
    j["consistent_payload"] = c;
  }
  return j;
}

nlohmann::json DriveGainReport(const RobotModel& model,
                               const std::string& log_path,
                               const std::string& unloaded_path,
                               bool weighted,
                               double known_mass,
                               const std::vector<double>& nominal,
                               const DriveGainResult& r) {
  nlohmann::json j;
  j["model"] = model.name();
  j["task"] = "drive_gains";
  j["log"] = log_path;
  j["unloaded_log"] = unloaded_path;
  j["samples"] = r.loaded_samples + r.unloaded_samples;
  j["loaded_samples"] = r.loaded_samples;
  j["unloaded_samples"] = r.unloaded_samples;
  j["method"] = weighted ? "wls" : "ols";
  j["known_payload_mass"] = known_mass;
  j["condition_number"] = r.condition_number;
  j["residual_rms"] = Vector(r.residual_rms);
  j["relative_error"] = r.relative_error;
  j["drive_gains"] = nlohmann::json::array();
  for (Eigen::Index i = 0; i < r.gains.size(); ++i) {
    const double k = nominal[static_cast<size_t>(i)];
    j["drive_gains"].push_back({{"joint", i + 1},
                                {"value", r.gains(i) * k},
                                {"std", r.gains_std(i) * k},
                                {"scale", r.gains(i)},
                                {"scale_std", r.gains_std(i)},
                                {"nominal", k}});
  }
  j["rank"] = r.base.rank;
  j["num_standard_parameters"] = r.base.num_standard_parameters;
  j["base_parameters"] = nlohmann::json::array();
  for (int k = 0; k < r.base.rank; ++k) {
    nlohmann::json combination = nlohmann::json::object();
    for (int c = 0; c < r.base.num_standard_parameters; ++c) {
      if (r.base.K(k, c) != 0.0) {
        combination[r.base.standard_names[c]] = r.base.K(k, c);
      }
    }
    const double value = r.beta(k), sd = r.beta_std(k);
    j["base_parameters"].push_back(
        {{"name", r.base.standard_names[r.base.independent[k]]},
         {"expression", r.base.combinations[k]},
         {"combination", combination},
         {"value", value},
         {"std", sd},
         {"std_percent",
          value != 0.0 ? nlohmann::json(100.0 * sd / std::abs(value))
                       : nlohmann::json(nullptr)}});
  }
  j["payload"] = {{"frame", FlangeFrame(model)},
                  {"mass", known_mass},
                  {"parameters", nlohmann::json::array()}};
  for (size_t k = 0; k < r.payload_names.size(); ++k) {
    j["payload"]["parameters"].push_back(
        {{"name", r.payload_names[k]},
         {"value", r.payload(static_cast<Eigen::Index>(k))},
         {"std", r.payload_std(static_cast<Eigen::Index>(k))}});
  }
  return j;
}

std::string PayloadYaml(const RobotModel& model,
                        const Vector10d& payload,
                        const std::string& source) {
  const PayloadProperties p = DescribePayload(payload, Matrix10d::Zero(), {});
  std::ostringstream out;
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  out << "# Payload of " << model.name() << ", identified from " << source
      << ",\n# in " << FlangeFrame(model)
      << ": centre of mass [m], inertia about it [kg m^2].\n"
      << "payload:\n  frame: " << model.payload_frame_name()
      << "\n  mass: " << p.mass << "\n  com: ["
      << p.com(0) << ", " << p.com(1) << ", " << p.com(2)
      << "]\n  inertia: [";
  for (int k = 0; k < 6; ++k) out << (k ? ", " : "") << p.inertia(k);
  out << "]  # Ixx, Ixy, Iyy, Ixz, Iyz, Izz\n";
  return out.str();
}

std::string PayloadUrdf(const RobotModel& model, const Vector10d& payload) {
  const PayloadProperties p = DescribePayload(payload, Matrix10d::Zero(), {});
  // The carrier's URDF link (its first merged link), with the payload
  // frame placed in it.
  const int carrier = model.payload_carrier();
  const std::vector<std::vector<std::string>>& links = model.body_links();
  const std::string parent =
      carrier + 1 < static_cast<int>(links.size()) &&
              !links[carrier + 1].empty()
          ? links[carrier + 1].front()
      : model.joint(carrier).name.empty()
          ? "link" + std::to_string(carrier + 1)
          : model.joint(carrier).name + "_link";
  const Eigen::Isometry3d& X = model.payload_frame();
  const Eigen::Vector3d rpy = X.linear().eulerAngles(2, 1, 0).reverse();
  std::ostringstream out;
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  out << "<?xml version=\"1.0\"?>\n"
      << "<!-- Payload of " << HtmlEscape(model.name())
      << ": a link on a fixed joint at the flange. Set the parent to the "
         "robot's flange link when pasting it into its URDF. -->\n"
      << "<robot name=\"" << HtmlEscape(model.name()) << "_payload\">\n"
      << "  <link name=\"payload\">\n    <inertial>\n"
      << "      <origin xyz=\"" << p.com(0) << " " << p.com(1) << " "
      << p.com(2) << "\" rpy=\"0 0 0\"/>\n"
      << "      <mass value=\"" << p.mass << "\"/>\n"
      << "      <inertia ixx=\"" << p.inertia(0) << "\" ixy=\"" << p.inertia(1)
      << "\" ixz=\"" << p.inertia(3) << "\" iyy=\"" << p.inertia(2)
      << "\" iyz=\"" << p.inertia(4) << "\" izz=\"" << p.inertia(5)
      << "\"/>\n    </inertial>\n  </link>\n"
      << "  <joint name=\"payload_mount\" type=\"fixed\">\n"
      << "    <parent link=\"" << HtmlEscape(parent) << "\"/>\n"
      << "    <child link=\"payload\"/>\n"
      << "    <origin xyz=\"" << X.translation().x() << " "
      << X.translation().y() << " " << X.translation().z() << "\" rpy=\""
      << rpy.x() << " " << rpy.y() << " " << rpy.z() << "\"/>\n"
      << "  </joint>\n</robot>\n";
  return out.str();
}

std::string PayloadSummary(const nlohmann::json& j) {
  std::ostringstream out;
  auto number = [](const nlohmann::json& v, const char* format) {
    return v.is_null() ? std::string("undetermined")
                       : FormatNumber(format, v.get<double>());
  };
  out << "identify: " << j["model"].get<std::string>() << ", "
      << j["samples"].get<long>() << " samples, " << j["task"].get<std::string>()
      << ", relative error "
      << FormatNumber("%.4g", j["relative_error"].get<double>()) << "\n";
  if (j["task"] == "payload") {
    const nlohmann::json& p = j["payload"];
    out << "  mass " << number(p["mass"], "%.6g") << " kg (std "
        << number(p["mass_std"], "%.2g") << ")\n  com [";
    for (int k = 0; k < 3; ++k) {
      out << (k ? ", " : "") << number(p["com"][k], "%.5g");
    }
    out << "] m\n  determined: " << p["determined"].size() << " of 10\n";
  } else {
    out << "  gains:";
    for (const auto& g : j["drive_gains"]) {
      out << " " << FormatNumber("%.5g", g["value"].get<double>()) << " ("
          << FormatNumber("%.2g", g["std"].get<double>()) << ")";
    }
    out << "\n";
  }
  return out.str();
}

std::string PayloadHtml(const nlohmann::json& j) {
  std::ostringstream out;
  auto cell = [](const nlohmann::json& v, const char* format) {
    return v.is_null() ? std::string("undetermined")
                       : FormatNumber(format, v.get<double>());
  };
  const bool payload = j["task"] == "payload";
  const std::string title = HtmlEscape(j["model"].get<std::string>()) +
                            (payload ? " payload" : " drive gains");
  out << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>" << title
      << "</title><style>body{font-family:sans-serif;margin:24px;"
      << "max-width:1000px}table{border-collapse:collapse}td,th{border:1px "
      << "solid #ccc;padding:2px 8px;text-align:right}td.l{text-align:left}"
      << "th{cursor:pointer;background:#f4f4f4}"
      << "</style></head><body><h1>" << title << "</h1><p>Log <code>"
      << HtmlEscape(j["log"].get<std::string>()) << "</code>";
  if (j.contains("unloaded_log")) {
    out << ", unloaded log <code>"
        << HtmlEscape(j["unloaded_log"].get<std::string>()) << "</code>";
  }
  out << ": " << j["samples"].get<long>() << " samples, method "
      << j["method"].get<std::string>() << ", condition number "
      << cell(j["condition_number"], "%.4g") << ".</p>";
  // The tables are drawn by the page's script from the report it embeds.
  if (payload) {
    const nlohmann::json& p = j["payload"];
    out << "<p>In " << HtmlEscape(p["frame"].get<std::string>())
        << ". Click a column's header to sort.</p>"
        << "<table id='payload-parameters'></table>";
    if (j.contains("consistent_payload")) {
      const nlohmann::json& c = j["consistent_payload"];
      out << "<p>Physically consistent payload: mass "
          << cell(c["mass"], "%.6g") << " kg, com [";
      for (int k = 0; k < 3; ++k) {
        out << (k ? ", " : "") << cell(c["com"][k], "%.5g");
      }
      out << "] m (" << (c["converged"].get<bool>() ? "converged" : "not converged")
          << ").</p>";
    }
  } else {
    out << "<h2>Drive gains</h2><table id='gains'></table>"
        << "<h2>Base parameters</h2><table id='parameters'></table>";
  }
  const std::string embedded = JsonForScript(j);
  out << "<script type='application/json' id='report'>" << embedded
      << "</script><script>" << PayloadPageScript() << "</script>";
  out << "</body></html>\n";
  return out.str();
}

}  // namespace ident
