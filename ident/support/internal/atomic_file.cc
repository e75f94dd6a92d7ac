#include "ident/support/internal/atomic_file.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fcntl.h>
#include <filesystem>
#include <optional>

#include "ident/support/error.h"
#include "ident/support/internal/commit_journal.h"
#include "ident/support/internal/input_file.h"
#include "ident/support/internal/interrupt.h"

namespace ident {
namespace fs = std::filesystem;
namespace {

// `.NAME.ident-KIND.PID` beside path.
std::string Sibling(const std::string& path, const char* kind) {
  const fs::path p(path);
  return (p.parent_path() /
          ("." + p.filename().string() + ".ident-" + kind + "." +
           std::to_string(::getpid())))
      .string();
}

bool Exists(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0;
}

// Where an output really goes: through a symbolic link at its path (a
// rename onto the link would replace the link, leaving its target stale).
std::string ThroughLinks(std::string path) {
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
    const fs::path target = fs::read_symlink(path, ec);
    if (ec) return path;
    path = (target.is_absolute() ? target
                                 : fs::path(path).parent_path() / target)
               .lexically_normal()
               .string();
  }
  internal::ThrowInputError(path + ": expected an output path, got a loop "
                                   "of symbolic links");
}

}  // namespace

namespace internal {
void CommitStep() {
  static int step = 0;
  static const char* kill_at = std::getenv("IDENT_TEST_KILL_AT_COMMIT_STEP");
  ++step;
  if (kill_at != nullptr && std::atoi(kill_at) == step) ::kill(::getpid(), SIGKILL);
}
}  // namespace internal

void CheckOutputPath(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return;  // a new path
  const char* kind = NonRegularFileKind(st.st_mode);
  IDENT_THROW_UNLESS(kind == nullptr,
                     path,
                     ": expected a regular file or a new path to write, got ",
                     kind);
}

void CheckNotAnInput(const std::string& output,
                     const std::vector<std::string>& inputs) {
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(output, ec);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const bool same = fs::exists(output, ec)
                          ? fs::equivalent(output, input, ec)
                          : fs::weakly_canonical(input, ec) == out;
    IDENT_THROW_UNLESS(!same,
                       output,
                       ": expected an output other than the inputs, got the ",
                       "input ",
                       input);
  }
}

void RemoveStaleLeftovers(const std::string& path) {
  // An interrupted commit first gets its earlier set back (it needs the
  // backups that are removed below).
  internal::RecoverInterruptedCommits(path);
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? "." : p.parent_path();
  const std::string prefix = "." + p.filename().string() + ".ident-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || internal::StaleOwner(name) == 0) continue;
    fs::remove_all(entry.path(), ec);
  }
}

AtomicFileWriter::AtomicFileWriter(const std::string& path)
    : path_(ThroughLinks(path)), temporary_(Sibling(path_, "tmp")) {
  CheckOutputPath(path_);
  RemoveStaleLeftovers(path_);
  // Registered before it exists, so that no signal can leave it behind.
  slot_ = internal::RegisterTemporaryFile(temporary_.c_str());
  out_.open(temporary_, std::ios::out | std::ios::trunc);
  if (!out_.good()) {
    internal::ForgetTemporaryFile(slot_);
    internal::ThrowInputError(
        internal::StrCat(path,
                         ": cannot create the file (is the folder there and "
                         "writable?)"));
  }
  out_.precision(17);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::remove(temporary_.c_str());
  }
  internal::ForgetTemporaryFile(slot_);
}

void AtomicFileWriter::Finish() {
  out_.flush();
  IDENT_THROW_UNLESS(out_.good(), path_, ": write failed");
  out_.close();
}

internal::CommitMember AtomicFileWriter::Member(
    const std::string& backup) const {
  internal::CommitMember m;
  m.target = fs::absolute(path_).string();
  m.temporary = fs::absolute(temporary_).string();
  m.backup = backup.empty() ? "" : fs::absolute(backup).string();
  m.earlier = !backup.empty();
  struct stat st;
  if (::stat(temporary_.c_str(), &st) == 0) {
    m.device = st.st_dev;
    m.inode = st.st_ino;
  }
  return m;
}

void AtomicFileWriter::Commit() { CommitTogether({this}); }

void CommitTogether(std::initializer_list<AtomicFileWriter*> files) {
  CommitTogether(std::vector<AtomicFileWriter*>(files));
}

void CommitTogether(const std::vector<AtomicFileWriter*>& files,
                    OutputFolder* folder) {
  for (AtomicFileWriter* file : files) file->Finish();
  const internal::SignalsHeld held;
  // Backups of the earlier files, so that a failed rename can put them
  // back.
  std::vector<std::string> backups(files.size());
  auto remove_backups = [&] {
    for (const std::string& b : backups) {
      if (!b.empty()) ::unlink(b.c_str());
    }
  };
  for (size_t i = 0; i < files.size(); ++i) {
    CheckOutputPath(files[i]->path_);
    if (!Exists(files[i]->path_)) continue;
    backups[i] = Sibling(files[i]->path_, "old");
    internal::CommitStep();
    if (::link(files[i]->path_.c_str(), backups[i].c_str()) != 0) {
      backups[i].clear();
      remove_backups();
      internal::ThrowInputError(files[i]->path_ +
                                ": cannot keep the earlier file while "
                                "replacing it; nothing written");
    }
  }
  if (folder != nullptr) {
    try {
      folder->CarryOver();
    } catch (const InputError&) {
      remove_backups();
      throw;
    }
  }
  // Several renames are not atomic together: a journal lets the next run
  // undo a commit that a kill cuts short. One rename needs none.
  std::optional<internal::CommitJournal> journal;
  if (files.size() + (folder != nullptr) > 1) {
    std::vector<internal::CommitMember> members;
    if (folder != nullptr) members.push_back(folder->Member());
    for (size_t i = 0; i < files.size(); ++i) {
      members.push_back(files[i]->Member(backups[i]));
    }
    try {
      journal.emplace(members);
    } catch (const InputError&) {
      remove_backups();
      throw;
    }
  }
  // Undo: the files already moved get their earlier version back.
  auto undo = [&](size_t moved) {
    for (size_t k = 0; k < moved; ++k) {
      if (!backups[k].empty()) {
        std::rename(backups[k].c_str(), files[k]->path_.c_str());
        backups[k].clear();
      } else {
        ::unlink(files[k]->path_.c_str());
      }
    }
    remove_backups();
  };
  for (size_t i = 0; i < files.size(); ++i) {
    internal::CommitStep();
    if (std::rename(files[i]->temporary_.c_str(), files[i]->path_.c_str()) ==
        0) {
      files[i]->committed_ = true;
      continue;
    }
    undo(i);
    internal::ThrowInputError(files[i]->path_ +
                              ": cannot move the finished file into place; "
                              "the earlier outputs are kept");
  }
  if (folder != nullptr) {
    try {
      folder->Swap();
    } catch (const InputError&) {
      undo(files.size());
      throw;
    }
  }
  if (journal) journal->Close();
  remove_backups();
  if (folder != nullptr) folder->RemoveEarlier();
  internal::MarkOutputsCommitted();
}

OutputFolder::OutputFolder(const std::string& path)
    : path_(fs::path(path).lexically_normal().string()) {
  if (!path_.empty() && path_.back() == '/' && path_.size() > 1) {
    path_.pop_back();
  }
  path_ = ThroughLinks(path_);
  staging_ = Sibling(path_, "new");
  struct stat st;
  if (::stat(path_.c_str(), &st) == 0) {
    IDENT_THROW_UNLESS(S_ISDIR(st.st_mode),
                       path_,
                       ": expected an output folder or a new path, got a ",
                       "file that is not a folder");
  }
  std::error_code ec;
  const fs::path parent = fs::path(path_).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  RemoveStaleLeftovers(path_);
  slots_.push_back(internal::RegisterTemporaryFile(staging_.c_str()));
  IDENT_THROW_UNLESS(::mkdir(staging_.c_str(), 0777) == 0,
                     path_,
                     ": cannot create the output folder (is its parent there ",
                     "and writable?)");
}

OutputFolder::~OutputFolder() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  for (int slot : slots_) internal::ForgetTemporaryFile(slot);
}

void OutputFolder::Write(const std::string& name, const std::string& text) {
  const std::string file = staging_ + "/" + name;
  // Files before the folder in the handler's registry: it removes both.
  slots_.insert(slots_.begin(), internal::RegisterTemporaryFile(file.c_str()));
  std::ofstream out(file, std::ios::out | std::ios::trunc | std::ios::binary);
  out << text;
  out.flush();
  IDENT_THROW_UNLESS(out.good(), path_, "/", name, ": write failed");
  names_.push_back(name);
}

void OutputFolder::CarryOver() {
  struct stat st;
  earlier_ = ::stat(path_.c_str(), &st) == 0;
  if (!earlier_) return;
  IDENT_THROW_UNLESS(S_ISDIR(st.st_mode),
                     path_,
                     ": expected an output folder, got a file");
  // What this run does not write comes along (hard links: no copy).
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path_, ec)) {
    const std::string name = entry.path().filename().string();
    if (std::find(names_.begin(), names_.end(), name) != names_.end()) {
      // Replaced: only a regular file may be (a folder by that name is the
      // user's, with what is in it).
      IDENT_THROW_UNLESS(entry.is_regular_file(ec) || entry.is_symlink(ec),
                         entry.path().string(),
                         ": expected a regular file or a new path to write, "
                         "got something else (a folder?); nothing written");
      continue;
    }
    const std::string to = staging_ + "/" + name;
    if (entry.is_directory(ec)) {
      fs::copy(entry.path(), to, fs::copy_options::recursive, ec);
    } else if (::link(entry.path().c_str(), to.c_str()) != 0) {
      fs::copy(entry.path(), to, ec);
    }
    IDENT_THROW_UNLESS(!ec,
                       entry.path().string(),
                       ": cannot carry it over into the new output folder; ",
                       "nothing written");
  }
}

internal::CommitMember OutputFolder::Member() const {
  internal::CommitMember m;
  m.folder = true;
  m.target = fs::absolute(path_).string();
  m.temporary = fs::absolute(staging_).string();
  m.earlier = earlier_;
  struct stat st;
  if (::stat(staging_.c_str(), &st) == 0) {
    m.device = st.st_dev;
    m.inode = st.st_ino;
  }
  return m;
}

void OutputFolder::Swap() {
  internal::CommitStep();
  const int done =
      earlier_ ? ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD,
                             path_.c_str(), RENAME_EXCHANGE)
               : ::rename(staging_.c_str(), path_.c_str());
  IDENT_THROW_UNLESS(done == 0,
                     path_,
                     ": cannot put the new output folder in place; the ",
                     "earlier one is kept");
  committed_ = true;
}

void OutputFolder::RemoveEarlier() {
  if (!earlier_) return;
  // The earlier folder is now at the staging name: a kill from here on
  // leaves it as a leftover the next run removes.
  internal::CommitStep();
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

}  // namespace ident
