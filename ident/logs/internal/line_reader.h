#pragma once

#include <cstddef>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ident {

/// The lines of a streamed input (a log), read in large chunks: each line
/// is a view into the chunk, found with memchr, so a gigabyte log costs no
/// per-character stream call and no copy. A line longer than max_bytes is
/// refused before more of it is held in memory.
class LineReader {
 public:
  /// @throws InputError "path: cannot open the file".
  LineReader(const std::string& path, std::size_t max_bytes);

  /// The next line, without its '\n', valid until the next call; false at
  /// the end of the file. `terminated` is false for a last line that lacks
  /// its newline (a file cut while being written).
  /// @throws InputError "path:line: expected a line of at most N bytes".
  bool Next(long line_number, std::string_view* line, bool* terminated);

 private:
  void RefuseCarriageReturnsAlone(std::string_view first) const;
  std::string path_;
  std::size_t max_bytes_;
  std::ifstream in_;
  // max_bytes plus a chunk, not initialised: its pages are touched only as
  // reads fill them.
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes of buffer_
  bool at_end_ = false;              // the file has no more bytes
  bool read_before_ = false;          // the first read is a short one
};

/// The lines of a regular file (a last line without its newline counts),
/// or -1 for anything else (a pipe cannot be read twice) or a file that
/// cannot be read.
long CountLines(const std::string& path);

}  // namespace ident
