#include "reports/model_export.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "ident/error.h"
#include "ident/urdf_reader.h"

namespace ident {

std::string ModelYamlWithParameters(const std::string& model_path,
                                    const DynamicParameters& parameters) {
  const bool urdf = model_path.size() >= 5 &&
                    model_path.compare(model_path.size() - 5, 5, ".urdf") == 0;
  IDENT_THROW_UNLESS(!urdf,
                     model_path,
                     ": expected a YAML model to export into, got a URDF "
                     "(name it from a model YAML with 'urdf:')");
  YAML::Node root;
  try {
    root = YAML::LoadFile(model_path);
  } catch (const YAML::Exception& e) {
    internal::ThrowInputError(
        internal::StrCat(model_path, ": expected a model YAML, got ", e.msg));
  }
  // A URDF the model names stays found from wherever the export goes.
  if (root["urdf"] && root["urdf"].IsScalar()) {
    const std::filesystem::path urdf_path(root["urdf"].as<std::string>());
    if (urdf_path.is_relative()) {
      root["urdf"] =
          std::filesystem::absolute(
              std::filesystem::path(model_path).parent_path() / urdf_path)
              .lexically_normal()
              .string();
    }
  }
  YAML::Node links(YAML::NodeType::Sequence), drive(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < parameters.links.cols(); ++i) {
    YAML::Node row(YAML::NodeType::Sequence);
    for (int k = 0; k < 10; ++k) row.push_back(parameters.links(k, i));
    row.SetStyle(YAML::EmitterStyle::Flow);
    links.push_back(row);
  }
  for (Eigen::Index i = 0; i < parameters.drive.cols(); ++i) {
    YAML::Node row(YAML::NodeType::Sequence);
    for (int k = 0; k < 4; ++k) row.push_back(parameters.drive(k, i));
    row.SetStyle(YAML::EmitterStyle::Flow);
    drive.push_back(row);
  }
  YAML::Node p;
  p["links"] = links;
  p["drive"] = drive;
  root["parameters"] = p;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string UrdfWithParameters(const std::string& model_path,
                               const DynamicParameters& parameters) {
  const bool urdf = model_path.size() >= 5 &&
                    model_path.compare(model_path.size() - 5, 5, ".urdf") == 0;
  if (urdf) return UrdfWithInertials(model_path, "", "", parameters.links);
  YAML::Node root;
  try {
    root = YAML::LoadFile(model_path);
  } catch (const YAML::Exception& e) {
    internal::ThrowInputError(
        internal::StrCat(model_path, ": expected a model YAML, got ", e.msg));
  }
  IDENT_THROW_UNLESS(root.IsMap() && root["urdf"] && root["urdf"].IsScalar(),
                     model_path,
                     ": expected a model from a URDF ('urdf:') to export a "
                     "URDF, got a DH model");
  auto text = [&](const char* key) {
    return root[key] && root[key].IsScalar() ? root[key].as<std::string>()
                                             : std::string();
  };
  std::filesystem::path path(text("urdf"));
  if (path.is_relative()) {
    path = std::filesystem::path(model_path).parent_path() / path;
  }
  return UrdfWithInertials(
      path.string(), text("root"), text("tip"), parameters.links);
}

}  // namespace ident
