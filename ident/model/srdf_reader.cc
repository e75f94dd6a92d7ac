#include "ident/model/srdf_reader.h"

#include <tinyxml.h>

#include <algorithm>
#include <filesystem>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {

std::vector<std::pair<std::string, std::string>> ReadSrdfDisabledPairs(
    const std::string& path) {
  const std::string text = ReadSmallFile(path);
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.RootElement();
  IDENT_THROW_UNLESS(!doc.Error() && robot != nullptr &&
                         std::string(robot->Value()) == "robot",
                     path,
                     ": expected an SRDF (XML with a <robot> element), got ",
                     doc.Error() ? doc.ErrorDesc() : "another document");
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const TiXmlElement* e = robot->FirstChildElement("disable_collisions");
       e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const char* a = e->Attribute("link1");
    const char* b = e->Attribute("link2");
    IDENT_THROW_UNLESS(a != nullptr && b != nullptr,
                       path,
                       ":",
                       e->Row(),
                       ": disable_collisions: expected link1 and link2, got ",
                       a == nullptr ? "no link1" : "no link2");
    pairs.emplace_back(a, b);
  }
  return pairs;
}

std::string FindSrdfBeside(const std::string& urdf_path,
                           const std::string& robot_name) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(fs::path(urdf_path)).parent_path();
  const fs::path parent = folder.parent_path();
  std::vector<std::string> found;
  std::error_code error;
  for (const fs::path& dir :
       {folder, parent, parent / "srdf", parent / "config"}) {
    for (const auto& entry : fs::directory_iterator(dir, error)) {
      if (entry.path().extension() != ".srdf") continue;
      // Only the root element's name is needed: a file that does not parse
      // is not this robot's.
      TiXmlDocument doc;
      if (!doc.LoadFile(entry.path().string().c_str())) continue;
      const TiXmlElement* robot = doc.RootElement();
      const char* name = robot != nullptr ? robot->Attribute("name") : nullptr;
      if (name != nullptr && robot_name == name) {
        found.push_back(entry.path().string());
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

}  // namespace ident
