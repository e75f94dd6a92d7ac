#include "ident/logs/log_format.h"

#include <filesystem>

#include "ident/model/internal/yaml_field_reader.h"
#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

// The columns of a UR controller's RTDE export, in its own order:
// timestamp, actual_q, actual_qd, actual_current, target_current,
// target_moment (joint side, N m), as recorded without a header.
std::vector<std::string> UrRtdeColumns(int n) {
  std::vector<std::string> names = {"timestamp"};
  for (const char* kind : {"actual_q_",
                           "actual_qd_",
                           "actual_current_",
                           "target_current_",
                           "target_moment_"}) {
    for (int i = 0; i < n; ++i) names.push_back(kind + std::to_string(i));
  }
  return names;
}

LogFormat Preset(const std::string& name, int n, LogFormat f) {
  f.acceleration_pattern = "";
  f.ignore_unknown_columns = true;
  if (name == "ur-rtde") {
    // Currents are what the robot measures; target_moment is a command.
    f.time_column = "timestamp";
    f.position_pattern = "actual_q_{i0}";
    f.velocity_pattern = "actual_qd_{i0}";
    f.torque_pattern = "";
    f.current_pattern = "actual_current_{i0}";
    f.headerless_names = UrRtdeColumns(n);
  } else if (name == "ros-joint-states") {
    // `rostopic echo -p /joint_states`: %time in nanoseconds, the joint
    // order in field.name0.. on every row.
    f.time_column = "%time|field.header.stamp";
    f.time_scale = 1e-9;
    f.joint_name_pattern = "field.name{i0}";
    f.position_pattern = "field.position{i0}";
    f.velocity_pattern = "field.velocity{i0}";
    f.torque_pattern = "field.effort{i0}";
  } else if (name == "franka") {
    // libfranka's RobotState: q, dq and the link-side torque sensors tau_J,
    // flattened with or without an underscore, from 0 or from 1.
    f.time_column = "time|t|timestamp";
    f.position_pattern = "q{i0}|q_{i0}|q[{i0}]|q{i}|q_{i}";
    f.velocity_pattern = "dq{i0}|dq_{i0}|dq[{i0}]|dq{i}|dq_{i}";
    f.torque_pattern =
        "tau_J{i0}|tau_J_{i0}|tau_J[{i0}]|tau_J{i}|tau_J_{i}";
  } else {
    std::string list;
    for (const std::string& p : LogFormatPresetNames()) {
      list += (list.empty() ? "" : ", ") + p;
    }
    internal::ThrowInputError("log format: expected a preset (" + list +
                              ") or a YAML file, got '" + name + "'");
  }
  return f;
}

// A column pattern as written in a format file: a string, a list of names
// or a list of 0-based column numbers, or nothing (no such columns).
std::string Pattern(const YamlFieldReader& r,
                    const YAML::Node& node,
                    const std::string& field) {
  if (node.IsNull()) return "";
  if (node.IsScalar()) return node.Scalar();
  if (!node.IsSequence()) {
    r.Fail(node, field, "expected a column name pattern or a list, got a map");
  }
  std::string joined;
  for (size_t k = 0; k < node.size(); ++k) {
    const std::string item = r.String(node[k], field);
    // A whole number is a 0-based column index, written "#k".
    const bool number = !item.empty() && item.find_first_not_of("0123456789") ==
                                             std::string::npos;
    if (number && item.size() > 6) {
      r.Fail(node[k], field, "expected a column number, got '" + item + "'");
    }
    joined += (k ? "," : "") + (number ? "#" + item : item);
  }
  return joined;
}

bool Bool(const YamlFieldReader& r,
          const YAML::Node& node,
          const std::string& field) {
  const std::string text = r.String(node, field);
  if (text == "true") return true;
  if (text == "false") return false;
  r.Fail(node, field, "expected true or false, got '" + text + "'");
}

LogFormat ReadFormatFile(const std::string& path, int n, LogFormat f) {
  const YamlFieldReader r(path);
  const YAML::Node root = LoadYamlFile(path);
  if (!root.IsMap()) {
    r.Fail(root, "", "expected a map of log format fields, got none");
  }
  r.OnlyKnownKeys(root,
                  "",
                  {"preset",
                   "columns",
                   "delimiter",
                   "time",
                   "time_scale",
                   "sample_period",
                   "position",
                   "velocity",
                   "acceleration",
                   "torque",
                   "current",
                   "torque_constants",
                   "scale",
                   "joint_order",
                   "joint_names",
                   "torque_file",
                   "degrees",
                   "motor_side",
                   "position_offsets",
                   "ignore_unknown_columns"});
  if (root["preset"]) {
    f = Preset(r.String(root["preset"], "preset"), n, f);
  }
  if (root["columns"]) {
    const YAML::Node c = root["columns"];
    if (!c.IsSequence()) r.Fail(c, "columns", "expected a list of names");
    f.headerless_names.clear();
    for (size_t k = 0; k < c.size(); ++k) {
      f.headerless_names.push_back(
          r.String(c[k], "columns[" + std::to_string(k) + "]"));
    }
  }
  if (root["delimiter"]) {
    const std::string d = r.String(root["delimiter"], "delimiter");
    if (d.size() != 1 || d == "\"" || d == "\n" || d == "\r") {
      r.Fail(root["delimiter"],
             "delimiter",
             "expected one character such as ',' or ';', got '" + d + "'");
    }
    f.delimiter = d[0];
  }
  auto pattern = [&](const char* key, std::string* out) {
    if (root[key]) *out = Pattern(r, root[key], key);
  };
  pattern("time", &f.time_column);
  pattern("position", &f.position_pattern);
  pattern("velocity", &f.velocity_pattern);
  pattern("acceleration", &f.acceleration_pattern);
  pattern("torque", &f.torque_pattern);
  pattern("current", &f.current_pattern);
  // The file's own choice of torques or currents wins over its preset's
  // (a preset of currents would otherwise take the torque columns' place).
  if (root["torque"] && root["current"]) {
    r.Fail(root["current"], "current",
           "expected torque or current columns, got both");
  }
  if (root["torque"]) f.current_pattern.clear();
  pattern("joint_names", &f.joint_name_pattern);
  auto positive = [&](const YAML::Node& node, const std::string& field) {
    const double v = r.Number(node, field);
    if (!(v > 0)) r.Fail(node, field, "expected a number > 0, got " + node.Scalar());
    return v;
  };
  if (root["time_scale"]) f.time_scale = positive(root["time_scale"], "time_scale");
  if (root["sample_period"]) {
    f.sample_period = positive(root["sample_period"], "sample_period");
    if (!root["time"]) f.time_column = "";
  }
  if (root["scale"]) {
    const YAML::Node s = root["scale"];
    if (!s.IsMap()) r.Fail(s, "scale", "expected a map such as {torque: 0.001}");
    r.OnlyKnownKeys(
        s, "scale", {"position", "velocity", "acceleration", "torque", "current"});
    for (const auto& [key, value] :
         {std::pair<const char*, double*>{"position", &f.position_scale},
          {"velocity", &f.velocity_scale},
          {"acceleration", &f.acceleration_scale},
          {"torque", &f.torque_scale},
          {"current", &f.current_scale}}) {
      if (s[key]) *value = positive(s[key], std::string("scale.") + key);
    }
  }
  if (root["torque_constants"]) {
    const YAML::Node k = root["torque_constants"];
    f.torque_constants = r.Numbers(k, "torque_constants", n);
    for (int i = 0; i < n; ++i) {
      positive(k[i], "torque_constants[" + std::to_string(i) + "]");
    }
  }
  if (root["joint_order"]) {
    const YAML::Node j = root["joint_order"];
    if (!j.IsSequence() || static_cast<int>(j.size()) != n) {
      r.Fail(j,
             "joint_order",
             "expected a list of " + std::to_string(n) + " joint names");
    }
    f.joint_order.clear();
    for (int i = 0; i < n; ++i) {
      f.joint_order.push_back(
          r.String(j[i], "joint_order[" + std::to_string(i) + "]"));
    }
  }
  if (root["torque_file"]) {
    const std::filesystem::path t = r.String(root["torque_file"], "torque_file");
    f.torque_path = t.is_absolute()
                        ? t.string()
                        : (std::filesystem::path(path).parent_path() / t).string();
  }
  if (root["degrees"]) f.degrees = Bool(r, root["degrees"], "degrees");
  if (root["motor_side"]) f.motor_side = Bool(r, root["motor_side"], "motor_side");
  if (root["ignore_unknown_columns"]) {
    f.ignore_unknown_columns =
        Bool(r, root["ignore_unknown_columns"], "ignore_unknown_columns");
  }
  if (root["position_offsets"]) {
    f.position_offsets = r.Numbers(root["position_offsets"], "position_offsets", n);
  }
  if (!f.current_pattern.empty() && !root["torque"]) f.torque_pattern = "";
  return f;
}

}  // namespace

const std::vector<std::string>& LogFormatPresetNames() {
  static const std::vector<std::string> names = {
      "ur-rtde", "ros-joint-states", "franka"};
  return names;
}

LogFormat LoadLogFormat(const std::string& name_or_path,
                        int num_joints,
                        const LogFormat& base) {
  const std::string ext =
      std::filesystem::path(name_or_path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    return ReadFormatFile(name_or_path, num_joints, base);
  }
  return Preset(name_or_path, num_joints, base);
}

}  // namespace ident
