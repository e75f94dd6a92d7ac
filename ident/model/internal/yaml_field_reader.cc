#include "ident/model/internal/yaml_field_reader.h"

#include <cctype>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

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

// The parser's events, only to tell an empty document (a lone null) from
// one with content.
class ContentEvents : public YAML::EventHandler {
 public:
  bool content = false;
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { content = true; }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {
    content = true;
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    content = true;
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    content = true;
  }
  void OnMapEnd() override {}
};

// Whether the text holds anything but blanks, comments, document markers
// and an explicit null.
bool HasContent(const std::string& text) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos &&
        (hash == 0 || std::isspace(static_cast<unsigned char>(line[hash - 1])))) {
      line.resize(hash);
    }
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const std::string word =
        line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    if (word != "---" && word != "..." && word != "null" && word != "~") {
      return true;
    }
  }
  return false;
}

// How many documents with content the text holds, at most 2. Not
// YAML::LoadAll: on a document it cannot read (a lone ',') yaml-cpp 0.7's
// LoadAll returns an empty document for ever, filling the memory (fixed
// upstream after 0.7); here the count stops at the first empty one.
int DocumentsWithContent(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  int documents = 0;
  for (;;) {
    ContentEvents events;
    if (!parser.HandleNextDocument(events) || !events.content) break;
    if (++documents == 2) break;
  }
  return documents;
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  const std::string text = ReadSmallFile(path);
  RefuseDeepNesting(path, text);
  YAML::Node root;
  try {
    IDENT_THROW_UNLESS(DocumentsWithContent(text) <= 1,
                       path,
                       ": expected one YAML document, got more (separated by "
                       "---)");
    root = YAML::Load(text);
    // yaml-cpp 0.7 reads some invalid text (a lone ',') as an empty
    // document instead of refusing it.
    IDENT_THROW_UNLESS(!root.IsNull() || !HasContent(text), path,
                       ": expected valid YAML, got text that yaml-cpp reads as "
                       "an empty document (a stray ',' or ':'?)");
  } catch (const YAML::Exception& e) {
    internal::ThrowInputError(
        internal::StrCat(path,
                         ":",
                         e.mark.line + 1,
                         ": expected valid YAML, got a syntax error (",
                         e.msg,
                         ")"));
  }
  long budget = kMostNodes;
  RefuseDuplicateKeys(path, root, &budget);
  return root;
}

}  // namespace ident
