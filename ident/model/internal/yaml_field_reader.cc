#include "ident/model/internal/yaml_field_reader.h"

#include <set>

#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

void RefuseDuplicateKeys(const std::string& path, const YAML::Node& node) {
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) RefuseDuplicateKeys(path, item);
  }
  if (!node.IsMap()) return;
  std::set<std::string> keys;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    IDENT_THROW_UNLESS(keys.insert(key).second,
                       path,
                       ":",
                       kv.first.Mark().line + 1,
                       ": ",
                       key,
                       ": expected each key once in a map, got it twice");
    RefuseDuplicateKeys(path, kv.second);
  }
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  const std::string text = ReadSmallFile(path);
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    internal::ThrowInputError(
        internal::StrCat(path,
                         ":",
                         e.mark.line + 1,
                         ": expected valid YAML, got a syntax error (",
                         e.msg,
                         ")"));
  }
  IDENT_THROW_UNLESS(documents.size() <= 1,
                     path,
                     ": expected one YAML document, got ",
                     documents.size(),
                     " (separated by ---)");
  const YAML::Node root = documents.empty() ? YAML::Node() : documents[0];
  RefuseDuplicateKeys(path, root);
  return root;
}

}  // namespace ident
