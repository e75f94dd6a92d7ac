#include "reports/model_export.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "ident/model/urdf_writer.h"
#include "ident/support/error.h"

namespace ident {
namespace {

// The same rule as LoadRobotModel: a .urdf file is a URDF, anything else a
// model YAML.
bool IsUrdfPath(const std::string& path) {
  return std::filesystem::path(path).extension() == ".urdf";
}

YAML::Node ReadModelYaml(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    internal::ThrowInputError(
        internal::StrCat(path, ": expected a model YAML, got ", e.msg));
  }
}

// The URDF a model YAML names, found as the model loader finds it: relative
// to the YAML's folder.
std::filesystem::path UrdfNamedBy(const YAML::Node& root,
                                  const std::string& model_path) {
  return std::filesystem::path(model_path).parent_path() /
         root["urdf"].as<std::string>();
}

// One flow-style row per column: the model file's layout of parameters.
YAML::Node RowPerColumn(const Eigen::MatrixXd& columns) {
  YAML::Node rows(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < columns.cols(); ++i) {
    YAML::Node row(YAML::NodeType::Sequence);
    for (Eigen::Index k = 0; k < columns.rows(); ++k) {
      row.push_back(columns(k, i));
    }
    row.SetStyle(YAML::EmitterStyle::Flow);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::string ModelYamlWithParameters(const std::string& model_path,
                                    const DynamicParameters& parameters) {
  IDENT_THROW_UNLESS(!IsUrdfPath(model_path),
                     model_path,
                     ": expected a YAML model to export into, got a URDF "
                     "(name it from a model YAML with 'urdf:')");
  YAML::Node root = ReadModelYaml(model_path);
  // A URDF the model names stays found from wherever the export goes.
  if (root["urdf"] && root["urdf"].IsScalar()) {
    root["urdf"] = std::filesystem::absolute(UrdfNamedBy(root, model_path))
                       .lexically_normal()
                       .string();
  }
  YAML::Node p;
  p["links"] = RowPerColumn(parameters.links);
  p["drive"] = RowPerColumn(parameters.drive);
  root["parameters"] = p;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string UrdfWithParameters(const RobotModel& model,
                               const DynamicParameters& parameters,
                               const DriveModel& drive) {
  IDENT_THROW_UNLESS(!model.urdf().empty(), model.source(),
                     ": expected a model from a URDF ('urdf:') to export a "
                     "URDF, got ", model.mjcf().empty() ? "a DH model"
                                                        : "an MJCF model");
  std::vector<std::string> joints;
  for (const Joint& j : model.joints()) joints.push_back(j.name);
  return UrdfWithDynamics(model.urdf(), joints, parameters, drive);
}

}  // namespace ident
