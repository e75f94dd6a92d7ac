#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace ident {
namespace internal {

/// One member of a commit: a file renamed from `temporary` onto `target`
/// (its earlier version hard-linked at `backup`, "" if there was none), or
/// a folder exchanged with `temporary` (its staging folder; `earlier`: an
/// earlier folder was there). `device`/`inode` identify what the commit
/// puts in place, so that a recovery undoes only what is still its own.
struct CommitMember {
  bool folder = false;
  std::string target, temporary, backup;
  bool earlier = false;
  dev_t device = 0;
  ino_t inode = 0;
};

/// The journal of a commit of several outputs, which no single rename can
/// make atomic (they may even be in different folders). Before the first
/// rename it writes `.ANCHOR.ident-journal.PID` beside the first member,
/// listing every member, and `.NAME.ident-commit.PID` beside each other
/// member, naming the journal. Removing the journal is the commit point: a
/// kill before it is undone, a kill after it completed, by the next run
/// that writes any of the members (RecoverInterruptedCommits).
class CommitJournal {
 public:
  /// @throws InputError if the journal cannot be written; nothing has
  /// been renamed then.
  explicit CommitJournal(const std::vector<CommitMember>& members);
  /// Without Close(), as after an undone commit: removes the files.
  ~CommitJournal();
  CommitJournal(const CommitJournal&) = delete;
  CommitJournal& operator=(const CommitJournal&) = delete;

  /// The commit point: the journal goes, then the pointers to it.
  void Close();

 private:
  std::string journal_;
  std::vector<std::string> pointers_;
  bool closed_ = false;
};

/// For the leftovers beside `path` of a run that is gone: a journal, or a
/// pointer to a journal that still exists, means its commit was cut short,
/// and every member it lists gets its earlier version back (the earlier
/// file or folder; none if there was none) where it still holds what that
/// run put there. A pointer whose journal is gone is of a finished commit.
void RecoverInterruptedCommits(const std::string& path);

/// The PID of a leftover named `.NAME.ident-KIND.PID` if that process is
/// gone, else 0.
pid_t StaleOwner(const std::string& leftover_name);

}  // namespace internal
}  // namespace ident
