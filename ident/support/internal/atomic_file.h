#pragma once

#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

namespace ident {
namespace internal {
struct CommitMember;
}  // namespace internal

/// Writes a file under a temporary name beside it and renames it into place
/// on Commit(), so that a failed or interrupted run never leaves a partial
/// file and never replaces an existing one. Without Commit() the temporary
/// file is removed, by the destructor or, on SIGINT/SIGTERM, by the handler
/// of InstallInterruptHandler. The temporary is `.NAME.ident-tmp.PID`;
/// leftovers of killed runs (their PID gone) are removed by the next writer
/// of the same path.
class AtomicFileWriter {
 public:
  /// @throws InputError if the path names something other than a regular
  /// file (a device such as /dev/null, a directory, a FIFO), or if the
  /// temporary file cannot be created.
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
  friend void CommitTogether(const std::vector<AtomicFileWriter*>&,
                             class OutputFolder*);
  void Finish();  // flush, check and close; throws on a write error
  internal::CommitMember Member(const std::string& backup) const;

  std::string path_, temporary_;
  std::ofstream out_;
  int slot_ = -1;  // in the interrupt handler's registry
  bool committed_ = false;
};

/// Commits several outputs of one run as a unit: every file is flushed and
/// checked before any is renamed; the earlier files are kept as hard-linked
/// backups (`.NAME.ident-old.PID`) until all renames have succeeded, and a
/// failed rename puts every earlier file back, so a failure leaves the
/// complete earlier set. A commit of several outputs is journaled
/// (internal::CommitJournal): after a kill at any point, the next run that
/// writes any of them restores the complete earlier set, or finds the new
/// one complete. SIGINT/SIGTERM are held meanwhile.
/// @throws InputError on a write or rename failure.
void CommitTogether(std::initializer_list<AtomicFileWriter*> files);
void CommitTogether(const std::vector<AtomicFileWriter*>& files,
                    class OutputFolder* folder = nullptr);

/// An output folder written as a whole: the files go into a staging
/// folder beside it (`.NAME.ident-new.PID`), which CommitTogether swaps
/// with the folder in one atomic exchange (Linux renameat2), so that a
/// failure or a kill at any point leaves the complete earlier folder or the
/// complete new one. Files of the earlier folder that this run does not
/// write are carried over (hard links); the earlier folder is then removed.
class OutputFolder {
 public:
  /// @throws InputError if the path names something that is not a folder,
  /// or the staging folder cannot be made.
  explicit OutputFolder(const std::string& path);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// Writes one file of the folder (in the staging folder).
  /// @throws InputError on a write failure.
  void Write(const std::string& name, const std::string& text);
  const std::string& path() const { return path_; }

 private:
  friend void CommitTogether(const std::vector<AtomicFileWriter*>&,
                             OutputFolder*);
  // The steps of CommitTogether: bring the earlier folder's other files
  // into the staging folder; the exchange (throws InputError, the earlier
  // folder untouched); the removal of the earlier folder.
  void CarryOver();
  internal::CommitMember Member() const;
  void Swap();
  void RemoveEarlier();

  std::string path_, staging_;
  std::vector<std::string> names_;
  std::vector<int> slots_;
  bool earlier_ = false;
  bool committed_ = false;
};

/// Refuses an output path that names a device, a directory or anything
/// else but a regular file or a new path.
/// @throws InputError "path: expected a regular file or a new path, got
/// a character device".
void CheckOutputPath(const std::string& path);

/// Refuses an output path that names one of the run's inputs (the same
/// file, by any path): writing it would destroy what is being read.
/// @throws InputError "out.csv: expected an output other than the inputs,
/// got the input traj.csv".
void CheckNotAnInput(const std::string& output,
                     const std::vector<std::string>& inputs);

/// Removes the leftovers (`.NAME.ident-*.PID`) that killed runs left for
/// `path`, those whose process no longer exists, after undoing the commit
/// they cut short (internal::RecoverInterruptedCommits).
void RemoveStaleLeftovers(const std::string& path);

namespace internal {
/// A step of a commit (a link, a rename, a folder exchange). For tests of
/// interrupted commits: with IDENT_TEST_KILL_AT_COMMIT_STEP=k in the
/// environment the process kills itself (SIGKILL) at its k-th step.
void CommitStep();
}  // namespace internal

}  // namespace ident
