#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "ident/model/model_file.h"
#include "ident/support/error.h"

namespace ident {

// Reads fields of one YAML file and reports errors as
// "file:line: field: expected ..., got ...".
class YamlFieldReader {
 public:
  explicit YamlFieldReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const YAML::Node& at,
                         const std::string& field,
                         const std::string& what) const {
    const int line =
        at.IsDefined() && at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    internal::ThrowInputError(
        line > 0 ? internal::StrCat(path_, ":", line, ": ", field, ": ", what)
                 : internal::StrCat(path_, ": ", field, ": ", what));
  }

  YAML::Node Required(const YAML::Node& map,
                      const std::string& key,
                      const std::string& field) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined() || node.IsNull()) {
      Fail(map, field, "expected a value, got none (missing field)");
    }
    return node;
  }

  double Number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar())
      Fail(node, field, "expected a number, got " + Kind(node));
    double value = 0.0;
    std::string lower = node.Scalar();
    for (char& ch : lower) ch = static_cast<char>(std::tolower(ch));
    if (lower == ".inf" || lower == "+.inf" || lower == "-.inf" ||
        lower == ".nan") {  // YAML's spellings of infinity and NaN
      Fail(
          node, field, "expected a finite number, got '" + node.Scalar() + "'");
    }
    if (!ParseModelNumber(node.Scalar(), &value)) {
      Fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) {
      Fail(
          node, field, "expected a finite number, got '" + node.Scalar() + "'");
    }
    return value;
  }

  std::string String(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar())
      Fail(node, field, "expected a string, got " + Kind(node));
    return node.Scalar();
  }

  std::vector<double> Numbers(const YAML::Node& node,
                              const std::string& field,
                              int expected_size) const {
    if (!node.IsSequence()) {
      Fail(node,
           field,
           "expected a list of " + std::to_string(expected_size) +
               " numbers, got " + Kind(node));
    }
    if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size) {
      Fail(node,
           field,
           "expected a list of " + std::to_string(expected_size) +
               " numbers, got " + std::to_string(node.size()));
    }
    std::vector<double> out;
    for (size_t i = 0; i < node.size(); ++i) {
      out.push_back(Number(node[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  void OnlyKnownKeys(const YAML::Node& map,
                     const std::string& field,
                     const std::vector<std::string>& known) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(kv.first,
             field.empty() ? key : field + "." + key,
             "expected one of " + list + ", got unknown field '" + key + "'");
      }
    }
  }

  const std::string& path() const { return path_; }

  /// What a node is, for messages: "a list", "a map", "'text'", "nothing".
  static std::string Kind(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Null:
        return "nothing";
      case YAML::NodeType::Scalar:
        return "'" + node.Scalar() + "'";
      default:
        return "nothing";
    }
  }

 private:
  std::string path_;
};

/// Reads a small YAML file (CheckInputFile's limits) as one document, with
/// errors as "file:line: ...": a syntax error, a second document, or a
/// key given twice in one map (yaml-cpp keeps the first silently).
YAML::Node LoadYamlFile(const std::string& path);

}  // namespace ident
