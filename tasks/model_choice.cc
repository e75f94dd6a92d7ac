#include "tasks/model_choice.h"

#include "ident/support/error.h"

namespace ident {

ModelLoadOptions LoadOptions(const ModelChoice& choice) {
  ModelLoadOptions load;
  load.root_link = choice.root;
  load.tip_link = choice.tip;
  load.joints = choice.joints;
  load.payload_link = choice.payload_link;
  load.package_paths = choice.package_path;
  for (const std::string& text : choice.hold) {
    const size_t equals = text.find('=');
    double value = 0.0;
    IDENT_THROW_UNLESS(equals != std::string::npos && equals > 0 &&
                           ParseModelNumber(text.substr(equals + 1), &value),
                       "--hold '", text, "': expected NAME=VALUE (a joint "
                       "off the chain and its position in rad or m), got ",
                       equals == std::string::npos || equals == 0
                           ? "no name before '='"
                           : "a value that is not a number");
    const std::string name = text.substr(0, equals);
    IDENT_THROW_UNLESS(load.hold.emplace(name, value).second, "--hold '",
                       text, "': expected each joint held once, got '", name,
                       "' twice");
  }
  return load;
}

}  // namespace ident
