#pragma once
// The readers take paths, so each fuzz input is written to a file first.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

namespace ident::fuzz {

/// Writes the input to a per-process file with the given extension (which
/// decides how LoadRobotModel reads it) and returns the path.
inline std::string WriteInput(const std::uint8_t* data,
                              std::size_t size,
                              const std::string& extension) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir != nullptr ? dir : "/tmp") +
                           "/ident_fuzz_" + std::to_string(getpid()) +
                           extension;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data),
             static_cast<std::streamsize>(size));
  return path;
}

}  // namespace ident::fuzz
