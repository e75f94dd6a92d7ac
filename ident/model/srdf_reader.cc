#include "ident/model/srdf_reader.h"

#include <tinyxml.h>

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

}  // namespace ident
