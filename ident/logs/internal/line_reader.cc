#include "ident/logs/internal/line_reader.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "ident/support/error.h"

namespace ident {
namespace {

// Bytes read at a time: large enough that a read costs nothing per line,
// small enough to stay in the caches.
constexpr std::size_t kChunkBytes = 1u << 20;
// The first read: enough for a header and some rows. A reader opened to
// look at the header then touches 16 fresh pages, not the buffer's 512
// (some 6 ms of page faults on the virtual machines we measure on).
constexpr std::size_t kFirstReadBytes = 1u << 16;

}  // namespace

LineReader::LineReader(const std::string& path, std::size_t max_bytes)
    : path_(path),
      max_bytes_(max_bytes),
      in_(path, std::ios::binary),
      // Room for a whole line of max_bytes plus a chunk after it.
      buffer_(new char[max_bytes + kChunkBytes]),
      capacity_(max_bytes + kChunkBytes) {
  IDENT_THROW_UNLESS(in_.good(), path, ": cannot open the file");
}

// Lines that end in '\r' alone (classic Mac files) read as one line whose
// "columns" run on: said by the first line, which then holds a '\r' before
// its end.
void LineReader::RefuseCarriageReturnsAlone(std::string_view first) const {
  const std::size_t cr = first.find('\r');
  IDENT_THROW_UNLESS(cr == std::string_view::npos || cr + 1 == first.size(),
                     path_, ":1: expected lines that end in \\n or \\r\\n, ",
                     "got lines that end in \\r alone (convert them: ",
                     "tr '\\r' '\\n')");
}

bool LineReader::Next(long line_number,
                      std::string_view* line,
                      bool* terminated) {
  std::size_t scanned = begin_;  // no '\n' in [begin_, scanned)
  for (;;) {
    const char* from = buffer_.get() + scanned;
    const void* newline = std::memchr(from, '\n', end_ - scanned);
    if (newline != nullptr) {
      const std::size_t at = static_cast<const char*>(newline) - buffer_.get();
      IDENT_THROW_UNLESS(at - begin_ <= max_bytes_,
                         path_, ":", line_number,
                         ": expected a line of at most ", max_bytes_,
                         " bytes, got a longer one");
      *line = std::string_view(buffer_.get() + begin_, at - begin_);
      *terminated = true;
      begin_ = at + 1;
      if (line_number == 1) RefuseCarriageReturnsAlone(*line);
      return true;
    }
    IDENT_THROW_UNLESS(end_ - begin_ <= max_bytes_,
                       path_, ":", line_number,
                       ": expected a line of at most ", max_bytes_,
                       " bytes, got a longer one");
    if (at_end_) {
      if (begin_ == end_) return false;
      *line = std::string_view(buffer_.get() + begin_, end_ - begin_);
      *terminated = false;
      begin_ = end_;
      if (line_number == 1) RefuseCarriageReturnsAlone(*line);
      return true;
    }
    // Keep the unfinished line, then append the next chunk after it.
    std::memmove(buffer_.get(), buffer_.get() + begin_, end_ - begin_);
    end_ -= begin_;
    scanned = end_;
    begin_ = 0;
    const std::size_t room = capacity_ - end_;
    in_.read(buffer_.get() + end_,
             static_cast<std::streamsize>(
                 read_before_ ? room : std::min(room, kFirstReadBytes)));
    read_before_ = true;
    const std::size_t got = static_cast<std::size_t>(in_.gcount());
    IDENT_THROW_UNLESS(got > 0 || in_.eof(), path_, ": cannot read the file");
    end_ += got;
    if (got == 0) at_end_ = true;
  }
}

long CountLines(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return -1;
  std::ifstream in(path, std::ios::binary);
  if (!in) return -1;
  std::vector<char> chunk(kChunkBytes);
  long lines = 0;
  char last = '\n';
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    // memchr from newline to newline: at the speed of the read itself,
    // where std::count took 3-4 times as long.
    const char* at = chunk.data();
    const char* const end = at + got;
    while ((at = static_cast<const char*>(std::memchr(at, '\n', end - at)))) {
      ++lines;
      ++at;
    }
    last = chunk[got - 1];
  }
  if (in.bad()) return -1;
  return lines + (last != '\n' ? 1 : 0);
}

}  // namespace ident
