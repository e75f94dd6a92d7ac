#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace ident {

/// Largest model, URDF, format or coefficients file read whole [bytes]: a
/// hand-written description is far smaller, and a mistaken path such as a
/// log or /dev/zero must not be read into memory.
constexpr std::uintmax_t kMaxSmallFileBytes = 64u << 20;

/// Checks that `path` names a regular file (following links), not a
/// device, FIFO or directory, whose size is at most max_bytes; first undoes
/// an interrupted commit that `path` was part of (RecoverInterruptedCommits),
/// so that what is read is a whole earlier or later set.
/// @throws InputError "path: expected a regular file, got a directory".
void CheckInputFile(const std::string& path,
                    std::uintmax_t max_bytes = UINTMAX_MAX);

/// What a stat() mode names when it is not a regular file ("a directory",
/// "a character device", ...), or nullptr for a regular file.
const char* NonRegularFileKind(unsigned int st_mode);

/// The whole text of a small input file, after CheckInputFile.
std::string ReadSmallFile(const std::string& path,
                          std::uintmax_t max_bytes = kMaxSmallFileBytes);

/// Whether text is valid UTF-8 without control characters: names that end
/// up in JSON reports and terminals must be.
bool IsPrintableUtf8(const std::string& text);

}  // namespace ident
