#include "ident/model/internal/urdf_document.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"
#include "ident/support/internal/nearest_names.h"

namespace ident {
namespace internal {
namespace {

// urdfdom reports what it cannot parse through console_bridge, on stderr and
// over several lines; this keeps the first error for our one-line message.
class FirstErrorRecorder : public console_bridge::OutputHandler {
 public:
  FirstErrorRecorder() { console_bridge::useOutputHandler(this); }
  ~FirstErrorRecorder() override {
    console_bridge::restorePreviousOutputHandler();
  }
  void log(const std::string& text,
           console_bridge::LogLevel level,
           const char*,
           int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) {
      first = text;
      // One line: urdfdom's texts may hold newlines and padding.
      std::replace(first.begin(), first.end(), '\n', ' ');
      first.erase(0, first.find_first_not_of(' '));
      first.erase(first.find_last_not_of(' ') + 1);
    }
  }
  std::string first;
};

// The numbers of one attribute ("1 0 0" or "0.5"), each checked finite
// and, for masses, inertias and limits, in range: urdfdom turns "1e999"
// or "nan" into 0 without a word.
void CheckNumbers(const std::string& path,
                  const TiXmlElement& element,
                  const char* attribute,
                  const std::string& where,
                  bool non_negative) {
  const char* text = element.Attribute(attribute);
  if (text == nullptr) return;
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    const bool number = end != word.c_str() && *end == '\0';
    const bool finite = number && std::isfinite(value);
    IDENT_THROW_UNLESS(finite && (!non_negative || value >= 0),
                       path,
                       ":",
                       element.Row(),
                       ": ",
                       where,
                       " ",
                       attribute,
                       finite ? ": expected a number >= 0, got "
                              : ": expected a finite number, got '",
                       word,
                       finite ? "" : "'");
  }
}

// What urdfdom does not check (or hangs on): every number finite and in
// range, each link with at most one parent joint, and no joint closing a
// cycle, so that the chain walks end.
void CheckUrdfDocument(const std::string& path, const std::string& text) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.RootElement();
  if (doc.Error() || robot == nullptr) return;  // urdfdom names the error
  std::map<std::string, std::string> parent_of, joint_of;  // child link ->
  for (const TiXmlElement* link = robot->FirstChildElement("link");
       link != nullptr;
       link = link->NextSiblingElement("link")) {
    const std::string where =
        std::string("link '") + (link->Attribute("name") ? link->Attribute("name") : "") + "'";
    for (const TiXmlElement* inertial = link->FirstChildElement("inertial");
         inertial != nullptr;
         inertial = inertial->NextSiblingElement("inertial")) {
      if (const TiXmlElement* o = inertial->FirstChildElement("origin")) {
        CheckNumbers(path, *o, "xyz", where + " inertial origin", false);
        CheckNumbers(path, *o, "rpy", where + " inertial origin", false);
      }
      if (const TiXmlElement* m = inertial->FirstChildElement("mass")) {
        CheckNumbers(path, *m, "value", where + " mass", true);
      }
      if (const TiXmlElement* i = inertial->FirstChildElement("inertia")) {
        for (const char* a : {"ixx", "iyy", "izz"}) {
          CheckNumbers(path, *i, a, where + " inertia", true);
        }
        for (const char* a : {"ixy", "ixz", "iyz"}) {
          CheckNumbers(path, *i, a, where + " inertia", false);
        }
      }
    }
  }
  for (const TiXmlElement* joint = robot->FirstChildElement("joint");
       joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = joint->Attribute("name") ? joint->Attribute("name") : "";
    const std::string where = "joint '" + name + "'";
    if (const TiXmlElement* o = joint->FirstChildElement("origin")) {
      CheckNumbers(path, *o, "xyz", where + " origin", false);
      CheckNumbers(path, *o, "rpy", where + " origin", false);
    }
    if (const TiXmlElement* a = joint->FirstChildElement("axis")) {
      CheckNumbers(path, *a, "xyz", where + " axis", false);
    }
    if (const TiXmlElement* l = joint->FirstChildElement("limit")) {
      CheckNumbers(path, *l, "lower", where + " limit", false);
      CheckNumbers(path, *l, "upper", where + " limit", false);
      CheckNumbers(path, *l, "effort", where + " limit", true);
      CheckNumbers(path, *l, "velocity", where + " limit", true);
    }
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    if (parent == nullptr || child == nullptr || !parent->Attribute("link") ||
        !child->Attribute("link")) {
      continue;  // urdfdom names what is missing
    }
    const std::string p = parent->Attribute("link"), c = child->Attribute("link");
    IDENT_THROW_UNLESS(p != c,
                       path,
                       ":",
                       joint->Row(),
                       ": ",
                       where,
                       ": expected a child link other than its parent, got '",
                       c,
                       "' for both");
    const auto [at, inserted] = parent_of.emplace(c, p);
    IDENT_THROW_UNLESS(inserted,
                       path,
                       ":",
                       joint->Row(),
                       ": ",
                       where,
                       ": link '",
                       c,
                       "': expected one parent joint, got a second (joint '",
                       joint_of[c],
                       "' before)");
    joint_of[c] = name;
  }
  // Walking up from any link must reach a root. Each link is walked once
  // (a link known to reach a root ends the walk), so that a URDF thousands
  // of links deep is checked in linear time.
  std::map<std::string, int> state;  // 1: on the current walk, 2: reaches a root
  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> walk;
    std::string link = start;
    while (parent_of.count(link) && state[link] != 2) {
      IDENT_THROW_UNLESS(state[link] != 1,
                         path,
                         ": joint '",
                         joint_of[start],
                         "': expected a tree of links, got a cycle through "
                         "link '",
                         start,
                         "'");
      state[link] = 1;
      walk.push_back(link);
      link = parent_of.at(link);
    }
    for (const std::string& l : walk) state[l] = 2;
  }
}

}  // namespace

// Parses a URDF file; one line naming the file on failure.
urdf::ModelInterfaceSharedPtr ParseUrdfFile(const std::string& path) {
  const std::string text = ReadSmallFile(path);
  CheckUrdfDocument(path, text);
  urdf::ModelInterfaceSharedPtr urdf;
  std::string problem;
  {
    FirstErrorRecorder errors;
    urdf = urdf::parseURDF(text);
    problem = errors.first;
  }
  IDENT_THROW_UNLESS(urdf != nullptr,
                     path,
                     ": expected a valid URDF document, got one urdfdom "
                     "cannot parse (",
                     problem.empty() ? "no reason given" : problem,
                     ")");
  return urdf;
}

namespace {

// The leaf links under `link` (the tips a chain from it can end at),
// quoted, at most eight and then how many more.
std::string LeafNames(const urdf::Link& link) {
  std::vector<std::string> leaves;
  std::vector<const urdf::Link*> open = {&link};
  while (!open.empty()) {
    const urdf::Link* l = open.back();
    open.pop_back();
    if (l->child_links.empty()) leaves.push_back(l->name);
    for (auto c = l->child_links.rbegin(); c != l->child_links.rend(); ++c) {
      open.push_back(c->get());
    }
  }
  std::string out;
  for (size_t k = 0; k < std::min<size_t>(8, leaves.size()); ++k) {
    out += (k ? ", '" : "'") + leaves[k] + "'";
  }
  if (leaves.size() > 8) {
    out += " and " + std::to_string(leaves.size() - 8) + " more";
  }
  return out;
}

}  // namespace

// The joints from `root_link` (empty: the URDF's root) to `tip_link` (empty:
// the single leaf), in order.
std::vector<urdf::JointConstSharedPtr> ChainJoints(
    const urdf::ModelInterface& urdf_model,
    const std::string& root_link,
    const std::string& tip_link,
    const std::string& path) {
  const urdf::ModelInterface* urdf = &urdf_model;
  const std::string root =
      root_link.empty() ? urdf->getRoot()->name : root_link;
  std::vector<std::string> links;
  for (const auto& [name, link] : urdf->links_) links.push_back(name);
  IDENT_THROW_UNLESS(urdf->getLink(root) != nullptr,
                     path,
                     ": root link '",
                     root,
                     "': expected a link of the URDF, got none by that "
                     "name",
                     NearestNames(root, links));
  std::string tip = tip_link;
  if (tip.empty()) {
    auto link = urdf->getLink(root);
    while (!link->child_links.empty()) {
      IDENT_THROW_UNLESS(link->child_links.size() == 1,
                         path,
                         ": link '",
                         link->name,
                         "' branches: expected a tip link to be named "
                         "(option --tip or 'tip:' in the model YAML), one "
                         "of the leaves ",
                         LeafNames(*link));
      link = link->child_links.front();
    }
    tip = link->name;
  }
  IDENT_THROW_UNLESS(urdf->getLink(tip) != nullptr,
                     path,
                     ": tip link '",
                     tip,
                     "': expected a link of the URDF, got none by that name",
                     NearestNames(tip, links));

  // Walk up from the tip to the root.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (auto link = urdf->getLink(tip); link->name != root;) {
    IDENT_THROW_UNLESS(link->parent_joint != nullptr,
                       path,
                       ": tip link '",
                       tip,
                       "': expected a descendant of root link '",
                       root,
                       "', got a link outside its subtree");
    chain.push_back(link->parent_joint);
    link = urdf->getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(chain.begin(), chain.end());

  return chain;
}

}  // namespace internal
}  // namespace ident
