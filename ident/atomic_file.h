#pragma once

#include <fstream>
#include <string>

namespace ident {

/// Writes a file under a temporary name beside it and renames it into place
/// on Commit(), so that a failed or interrupted run never leaves a partial
/// file and never replaces an existing one. Without Commit() the temporary
/// file is removed.
class AtomicFileWriter {
 public:
  /// @throws InputError if the temporary file cannot be created.
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& stream() { return out_; }
  /// Flushes, checks for write errors and renames into place.
  /// @throws InputError on a write or rename failure.
  void Commit();

 private:
  std::string path_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace ident
