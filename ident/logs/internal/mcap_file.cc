#include "ident/logs/internal/mcap_file.h"

#include <lz4frame.h>
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace internal {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr size_t kMagicSize = 8;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

// Little-endian fields of one record (or of a chunk's records), each
// checked against the bytes left; errors name the byte in the file.
class Fields {
 public:
  Fields(const std::string& path, const char* data, size_t size,
         size_t file_offset)
      : path_(path), data_(data), size_(size), base_(file_offset) {}

  size_t left() const { return size_ - at_; }
  size_t offset() const { return base_ + at_; }

  std::uint64_t Uint(int bytes, const char* what) {
    Need(bytes, what);
    std::uint64_t v = 0;
    for (int k = bytes - 1; k >= 0; --k) {
      v = (v << 8) | static_cast<unsigned char>(data_[at_ + k]);
    }
    at_ += bytes;
    return v;
  }
  std::string Bytes(std::uint64_t n, const char* what) {
    Need(n, what);
    std::string out(data_ + at_, n);
    at_ += n;
    return out;
  }
  // A string or byte array with a 4-byte length.
  std::string Prefixed(const char* what) { return Bytes(Uint(4, what), what); }
  const char* here() const { return data_ + at_; }
  void Skip(std::uint64_t n, const char* what) {
    Need(n, what);
    at_ += n;
  }

  [[noreturn]] void Fail(const std::string& expected,
                         const std::string& got) const {
    ThrowInputError(StrCat(path_, ": byte ", offset(), ": expected ",
                           expected, ", got ", got));
  }

 private:
  void Need(std::uint64_t n, const char* what) const {
    if (n > left()) {
      Fail(StrCat(what, " (", n, " bytes)"),
           StrCat("the record cut short after ", left(), " bytes"));
    }
  }

  const std::string& path_;
  const char* data_;
  size_t size_;
  size_t base_;
  size_t at_ = 0;
};

std::string Decompress(const std::string& compression,
                       const std::string& in, std::uint64_t size,
                       const Fields& chunk) {
  // A chunk cannot hold more than this: a claimed size beyond it is a
  // damaged (or hostile) file, not memory to allocate.
  const std::uint64_t most = std::min<std::uint64_t>(
      std::uint64_t(1) << 30, 1024 * std::uint64_t(in.size()) + (1 << 20));
  if (size > most) {
    chunk.Fail(StrCat("an uncompressed chunk size up to ", most),
               std::to_string(size));
  }
  std::string out(size, '\0');
  if (compression == "zstd") {
    const size_t done = ZSTD_decompress(out.data(), out.size(), in.data(),
                                        in.size());
    if (ZSTD_isError(done) || done != size) {
      chunk.Fail(StrCat("a zstd chunk of ", size, " bytes"),
                 ZSTD_isError(done) ? ZSTD_getErrorName(done)
                                    : StrCat(done, " bytes"));
    }
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* context = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) {
      chunk.Fail("an lz4 decompression context", "none");
    }
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> owner(
        context, &LZ4F_freeDecompressionContext);
    size_t in_at = 0, out_at = 0;
    size_t hint = 1;
    while (hint != 0 && in_at < in.size()) {
      size_t out_size = out.size() - out_at, in_size = in.size() - in_at;
      hint = LZ4F_decompress(context, out.data() + out_at, &out_size,
                             in.data() + in_at, &in_size, nullptr);
      if (LZ4F_isError(hint)) {
        chunk.Fail(StrCat("an lz4 frame of ", size, " bytes"),
                   LZ4F_getErrorName(hint));
      }
      if (in_size == 0 && out_size == 0) break;  // no progress: cut short
      in_at += in_size;
      out_at += out_size;
    }
    if (hint != 0 || out_at != size) {
      chunk.Fail(StrCat("an lz4 frame of ", size, " bytes"),
                 StrCat(out_at, " bytes", hint != 0 ? " (cut short)" : ""));
    }
    return out;
  }
  chunk.Fail("chunk compression '', zstd or lz4", "'" + compression + "'");
}

struct Reader {
  const std::string& path;
  std::map<int, BagTopicInfo>* topics;
  const BagMessageVisitor& visit;
  std::map<int, std::string> schemas;  // id -> message type
  bool stop = false;

  // Records in `data` (the data section, or a chunk's records); false
  // once the data section ends.
  bool Records(const char* data, size_t size, size_t file_offset,
               bool in_chunk) {
    Fields f(path, data, size, file_offset);
    while (f.left() > 0 && !stop) {
      const size_t record_offset = f.offset();
      const auto opcode = static_cast<std::uint8_t>(f.Uint(1, "an opcode"));
      const std::uint64_t length = f.Uint(8, "a record length");
      const char* content = f.here();
      const size_t content_offset = f.offset();
      f.Skip(length, opcode == kChunk     ? "a chunk record"
                     : opcode == kMessage ? "a message record"
                                          : "a record");
      Fields r(path, content, length, content_offset);
      switch (opcode) {
        case kSchema: {
          const int id = static_cast<int>(r.Uint(2, "a schema id"));
          schemas[id] = r.Prefixed("a schema name");
          break;
        }
        case kChannel: {
          const int id = static_cast<int>(r.Uint(2, "a channel id"));
          const int schema = static_cast<int>(r.Uint(2, "a schema id"));
          BagTopicInfo& topic = (*topics)[id];
          topic.name = r.Prefixed("a topic name");
          topic.serialization_format = r.Prefixed("a message encoding");
          const auto found = schemas.find(schema);
          topic.type = found == schemas.end() ? "" : found->second;
          break;
        }
        case kMessage: {
          const int channel = static_cast<int>(r.Uint(2, "a channel id"));
          r.Uint(4, "a sequence number");
          const auto time = static_cast<std::int64_t>(r.Uint(8, "a log time"));
          r.Uint(8, "a publish time");
          const auto topic = topics->find(channel);
          if (topic == topics->end()) {
            r.Fail("a message on a channel defined before it",
                   StrCat("channel ", channel));
          }
          ++topic->second.message_count;
          if (!visit(topic->second.name, time, r.Bytes(r.left(), "data"))) {
            stop = true;
          }
          break;
        }
        case kChunk: {
          if (in_chunk) r.Fail("no chunk inside a chunk", "one");
          r.Uint(8, "a start time");
          r.Uint(8, "an end time");
          const std::uint64_t size = r.Uint(8, "an uncompressed size");
          r.Uint(4, "a CRC");
          const std::string compression = r.Prefixed("a compression name");
          const std::uint64_t stored = r.Uint(8, "a records length");
          const size_t records_offset = r.offset();
          const std::string records = r.Bytes(stored, "the chunk's records");
          if (compression.empty()) {
            if (stored != size) {
              r.Fail(StrCat("an uncompressed chunk of ", size, " bytes"),
                     StrCat(stored, " bytes"));
            }
            Records(records.data(), records.size(), records_offset, true);
          } else {
            const std::string plain = Decompress(compression, records, size, r);
            // Offsets inside a decompressed chunk: the chunk's own.
            Records(plain.data(), plain.size(), record_offset, true);
          }
          break;
        }
        case kDataEnd:
        case kFooter:
          if (!in_chunk) return false;
          break;
        default:  // header, indexes, attachments, metadata, statistics
          break;
      }
    }
    return true;
  }
};

}  // namespace

void ReadMcapFile(const std::string& path,
                  std::map<int, BagTopicInfo>* topics,
                  const BagMessageVisitor& visit) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  IDENT_THROW_UNLESS(in, path, ": cannot open it");
  const std::string bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  if (bytes.size() < kMagicSize ||
      std::memcmp(bytes.data(), kMagic, kMagicSize) != 0) {
    ThrowInputError(path + ": byte 0: expected the MCAP magic, got " +
                    (bytes.size() < kMagicSize ? "a shorter file"
                                               : "other bytes"));
  }
  Reader reader{path, topics, visit, {}};
  reader.Records(bytes.data() + kMagicSize, bytes.size() - kMagicSize,
                 kMagicSize, false);
}

}  // namespace internal
}  // namespace ident
