#include "ident/model/internal/yaml_field_reader.h"

#include <cctype>
#include <set>

#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

// Nodes a file may expand to through its aliases: a YAML alias shares its
// anchor's node, so nested aliases of a 1 kB file reach 9^10 nodes, and
// every reader after this one would walk them all.
constexpr long kMostNodes = 1 << 20;

void RefuseDuplicateKeys(const std::string& path,
                         const YAML::Node& node,
                         long* budget) {
  IDENT_THROW_UNLESS(--*budget >= 0,
                     path,
                     ": expected at most ",
                     kMostNodes,
                     " YAML nodes with its aliases expanded, got more "
                     "(aliases of aliases?)");
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) RefuseDuplicateKeys(path, item, budget);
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
    RefuseDuplicateKeys(path, kv.second, budget);
  }
}

// The deepest flow nesting ([ and { outside quotes and comments) any file
// of ours needs is a handful; yaml-cpp gives up on deep nesting with a
// message that does not say so ("bad file"), or runs out of stack.
constexpr int kDeepestNesting = 64;

void RefuseDeepNesting(const std::string& path, const std::string& text) {
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || std::isspace(
                                          static_cast<unsigned char>(text[i - 1])))) {
      comment = true;
    } else if (c == '[' || c == '{') {
      IDENT_THROW_UNLESS(++depth <= kDeepestNesting, path, ":", line,
                         ": expected YAML nested at most ", kDeepestNesting,
                         " levels deep, got deeper");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  const std::string text = ReadSmallFile(path);
  RefuseDeepNesting(path, text);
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
  long budget = kMostNodes;
  RefuseDuplicateKeys(path, root, &budget);
  return root;
}

}  // namespace ident
