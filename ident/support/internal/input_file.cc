#include "ident/support/internal/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "ident/support/error.h"
#include "ident/support/internal/commit_journal.h"

namespace ident {

const char* NonRegularFileKind(unsigned int st_mode) {
  return S_ISREG(st_mode)    ? nullptr
         : S_ISDIR(st_mode)  ? "a directory"
         : S_ISCHR(st_mode)  ? "a character device"
         : S_ISBLK(st_mode)  ? "a block device"
         : S_ISFIFO(st_mode) ? "a FIFO"
         : S_ISSOCK(st_mode) ? "a socket"
                             : "not a regular file";
}

void CheckInputFile(const std::string& path, std::uintmax_t max_bytes) {
  // A set of outputs whose commit a kill cut short is put back whole
  // before anything reads one of them (as SQLite's readers roll back a hot
  // journal): a reader never sees a mixed set.
  internal::RecoverInterruptedCommits(path);
  struct stat st;
  IDENT_THROW_UNLESS(::stat(path.c_str(), &st) == 0,
                     path,
                     ": cannot open the file (",
                     std::strerror(errno),
                     ")");
  const char* kind = NonRegularFileKind(st.st_mode);
  IDENT_THROW_UNLESS(kind == nullptr, path, ": expected a regular file, got ", kind);
  IDENT_THROW_UNLESS(static_cast<std::uintmax_t>(st.st_size) <= max_bytes,
                     path,
                     ": expected a file of at most ",
                     max_bytes >> 20,
                     " MiB, got ",
                     static_cast<std::uintmax_t>(st.st_size) >> 20,
                     " MiB");
}

std::string ReadSmallFile(const std::string& path, std::uintmax_t max_bytes) {
  CheckInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  IDENT_THROW_UNLESS(in.good(), path, ": cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool IsPrintableUtf8(const std::string& text) {
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) return false;
    const int extra = c < 0x80            ? 0
                      : (c >> 5) == 0x6   ? 1
                      : (c >> 4) == 0xe   ? 2
                      : (c >> 3) == 0x1e  ? 3
                                          : -1;
    if (extra < 0) return false;
    for (int k = 1; k <= extra; ++k) {
      if (i + k >= text.size() ||
          (static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) {
        return false;
      }
    }
    i += 1 + extra;
  }
  return true;
}

}  // namespace ident
