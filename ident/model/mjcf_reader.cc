#include "ident/model/mjcf_reader.h"

#include "ident/model/internal/mjcf_document.h"

namespace ident {

RobotDescription ReadMjcf(const std::string& path,
                          const MjcfReadOptions& options) {
  RobotDescription d = internal::ReadMjcfChain(path, options).description;
  d.mjcf = path;
  return d;
}

}  // namespace ident
