#include "ident/logs/internal/cdr_joint_state.h"

#include <cstring>

#include "ident/support/error.h"

namespace ident {
namespace internal {
namespace {

// CDR fields after the 4-byte encapsulation header: each primitive aligned
// to its size, counted from the end of that header.
class CdrReader {
 public:
  CdrReader(const std::string& data, const std::string& where)
      : data_(data), where_(where) {
    if (data.size() < 4 || data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
      Fail("the CDR encapsulation 00 00 (big-endian) or 00 01 (little-endian)",
           data.size() < 4 ? "a shorter message" : "another one");
    }
    little_ = data[1] == 1;
  }

  std::uint64_t Uint(size_t bytes, const char* what) {
    at_ = 4 + (at_ - 4 + bytes - 1) / bytes * bytes;  // align
    Need(bytes, what);
    std::uint64_t v = 0;
    for (size_t k = 0; k < bytes; ++k) {
      const auto byte = static_cast<unsigned char>(
          data_[at_ + (little_ ? bytes - 1 - k : k)]);
      v = (v << 8) | byte;
    }
    at_ += bytes;
    return v;
  }
  double Double(const char* what) {
    const std::uint64_t bits = Uint(8, what);
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  std::string String(const char* what) {
    const std::uint64_t n = Uint(4, what);
    Need(n, what);
    // The length counts a terminating NUL.
    std::string s = data_.substr(at_, n > 0 ? n - 1 : 0);
    at_ += n;
    return s;
  }
  // A sequence length, at most the elements the bytes left can hold.
  std::uint64_t Count(size_t element_bytes, const char* what) {
    const std::uint64_t n = Uint(4, what);
    if (n > (data_.size() - at_) / element_bytes) {
      Fail(StrCat(what, ": at most ", (data_.size() - at_) / element_bytes,
                  " elements in the bytes left"),
           std::to_string(n));
    }
    return n;
  }

  [[noreturn]] void Fail(const std::string& expected,
                         const std::string& got) const {
    ThrowInputError(StrCat(where_, ": byte ", at_, ": expected ", expected,
                           ", got ", got));
  }

 private:
  void Need(std::uint64_t n, const char* what) const {
    if (at_ > data_.size() || n > data_.size() - at_) {
      Fail(StrCat(what, " (", n, " bytes)"), "the message cut short");
    }
  }
  const std::string& data_;
  const std::string& where_;
  bool little_ = true;
  size_t at_ = 4;
};

class CdrWriter {
 public:
  CdrWriter() : out_("\x00\x01\x00\x00", 4) {}
  void Uint(std::uint64_t v, size_t bytes) {
    while ((out_.size() - 4) % bytes != 0) out_ += '\0';
    for (size_t k = 0; k < bytes; ++k) out_ += static_cast<char>(v >> (8 * k));
  }
  void Double(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    Uint(bits, 8);
  }
  void String(const std::string& s) {
    Uint(s.size() + 1, 4);
    out_ += s;
    out_ += '\0';
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

}  // namespace

JointStateMessage DecodeJointState(const std::string& cdr,
                                   const std::string& where) {
  CdrReader r(cdr, where);
  JointStateMessage m;
  const auto sec = static_cast<std::int32_t>(r.Uint(4, "header.stamp.sec"));
  const auto nanosec = r.Uint(4, "header.stamp.nanosec");
  if (nanosec >= 1000000000) {
    r.Fail("header.stamp.nanosec below 1e9 (builtin_interfaces/Time)",
           std::to_string(nanosec));
  }
  m.stamp = std::int64_t(sec) * 1000000000 + std::int64_t(nanosec);
  r.String("header.frame_id");
  const std::uint64_t names = r.Count(4, "name");
  for (std::uint64_t k = 0; k < names; ++k) m.name.push_back(r.String("name"));
  for (auto* field : {&m.position, &m.velocity, &m.effort}) {
    const char* what = field == &m.position   ? "position"
                       : field == &m.velocity ? "velocity"
                                              : "effort";
    const std::uint64_t n = r.Count(8, what);
    for (std::uint64_t k = 0; k < n; ++k) field->push_back(r.Double(what));
  }
  return m;
}

std::string EncodeJointState(const JointStateMessage& m) {
  CdrWriter w;
  const std::int64_t sec = m.stamp >= 0 ? m.stamp / 1000000000
                                        : -((-m.stamp + 999999999) / 1000000000);
  w.Uint(static_cast<std::uint32_t>(sec), 4);
  w.Uint(static_cast<std::uint64_t>(m.stamp - sec * 1000000000), 4);
  w.String("");
  w.Uint(m.name.size(), 4);
  for (const std::string& s : m.name) w.String(s);
  for (const auto* field : {&m.position, &m.velocity, &m.effort}) {
    w.Uint(field->size(), 4);
    for (double v : *field) w.Double(v);
  }
  return w.bytes();
}

}  // namespace internal
}  // namespace ident
