#pragma once

#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

namespace ident {

/// Writes a file under a temporary name beside it and renames it into place
/// on Commit(), so that a failed or interrupted run never leaves a partial
/// file and never replaces an existing one. Without Commit() the temporary
/// file is removed, by the destructor or, on SIGINT/SIGTERM, by the handler
/// of InstallInterruptHandler.
class AtomicFileWriter {
 public:
  /// @throws InputError if the temporary file cannot be created.
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& stream() { return out_; }
  const std::string& path() const { return path_; }
  /// Flushes, checks for write errors and renames into place.
  /// @throws InputError on a write or rename failure.
  void Commit();

 private:
  friend void CommitTogether(const std::vector<AtomicFileWriter*>&);
  void Finish();   // flush, check and close; throws on a write error
  void Install();  // rename into place

  std::string path_, temporary_;
  std::ofstream out_;
  int slot_ = -1;  // in the interrupt handler's registry
  bool committed_ = false;
};

/// Commits several outputs of one run as a unit: every file is flushed and
/// checked before any is renamed, and SIGINT/SIGTERM are held during the
/// renames, so a run leaves all of them or (on a write error or a signal
/// before) none.
/// @throws InputError on a write or rename failure.
void CommitTogether(std::initializer_list<AtomicFileWriter*> files);
void CommitTogether(const std::vector<AtomicFileWriter*>& files);

}  // namespace ident
