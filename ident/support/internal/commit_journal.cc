#include "ident/support/internal/commit_journal.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "ident/support/error.h"
#include "ident/support/internal/atomic_file.h"

namespace ident {
namespace internal {
namespace fs = std::filesystem;
namespace {

constexpr char kJournalHeader[] = "ident commit journal 1";
constexpr char kPointerHeader[] = "ident commit pointer 1";

// `.NAME.ident-KIND.PID` beside path, absolute: the next run may start
// elsewhere.
std::string AbsoluteSibling(const std::string& path, const char* kind) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  return (p.parent_path() / ("." + p.filename().string() + ".ident-" + kind +
                             "." + std::to_string(::getpid())))
      .string();
}

// Fields as "LENGTH BYTES\n": any byte may appear in a path.
void PutField(std::ostream& out, const std::string& field) {
  out << field.size() << ' ' << field << '\n';
}

bool GetField(std::istream& in, std::string* field) {
  size_t size = 0;
  if (!(in >> size) || in.get() != ' ' || size > (1u << 16)) return false;
  field->assign(size, '\0');
  return static_cast<bool>(in.read(field->data(), size)) && in.get() == '\n';
}

void WriteOrThrow(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::out | std::ios::trunc | std::ios::binary);
  out << text;
  out.flush();
  IDENT_THROW_UNLESS(out.good(),
                     path,
                     ": cannot write the commit journal; nothing written");
}

struct Journal {
  std::vector<CommitMember> members;
  std::vector<std::string> pointers;
};

std::optional<Journal> ReadJournal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line != kJournalHeader) return std::nullopt;
  Journal j;
  std::string kind;
  while (GetField(in, &kind)) {
    if (kind == "pointer") {
      std::string pointer;
      if (!GetField(in, &pointer)) return std::nullopt;
      j.pointers.push_back(pointer);
      continue;
    }
    CommitMember m;
    std::string earlier, device, inode;
    if (!GetField(in, &m.target) || !GetField(in, &m.temporary) ||
        !GetField(in, &m.backup) || !GetField(in, &earlier) ||
        !GetField(in, &device) || !GetField(in, &inode)) {
      return std::nullopt;
    }
    m.folder = kind == "folder";
    m.earlier = earlier == "1";
    m.device = static_cast<dev_t>(std::strtoull(device.c_str(), nullptr, 10));
    m.inode = static_cast<ino_t>(std::strtoull(inode.c_str(), nullptr, 10));
    j.members.push_back(m);
  }
  return j;
}

// Does `path` hold what the interrupted commit put there?
bool HoldsTheNewVersion(const CommitMember& m) {
  struct stat st;
  return ::lstat(m.target.c_str(), &st) == 0 && st.st_dev == m.device &&
         st.st_ino == m.inode;
}

void UndoMember(const CommitMember& m) {
  std::error_code ec;
  if (m.folder) {
    if (HoldsTheNewVersion(m)) {
      if (m.earlier) {
        // The earlier folder waits at the staging name: swap it back.
        ::renameat2(AT_FDCWD, m.temporary.c_str(), AT_FDCWD, m.target.c_str(),
                    RENAME_EXCHANGE);
      } else {
        fs::remove_all(m.target, ec);
      }
    }
    fs::remove_all(m.temporary, ec);  // the new folder, not yet in place
    return;
  }
  if (HoldsTheNewVersion(m)) {
    if (m.backup.empty()) {
      ::unlink(m.target.c_str());
    } else {
      std::rename(m.backup.c_str(), m.target.c_str());
    }
  }
  ::unlink(m.temporary.c_str());
  if (!m.backup.empty()) ::unlink(m.backup.c_str());
}

// Idempotent: a recovery that is itself killed is done again next time.
void UndoCommit(const std::string& journal_path) {
  const std::optional<Journal> journal = ReadJournal(journal_path);
  if (journal) {
    for (const CommitMember& m : journal->members) UndoMember(m);
    for (const std::string& p : journal->pointers) ::unlink(p.c_str());
  }
  ::unlink(journal_path.c_str());
}

std::string PointedJournal(const std::string& pointer_path) {
  std::ifstream in(pointer_path, std::ios::binary);
  std::string line, journal;
  if (!std::getline(in, line) || line != kPointerHeader ||
      !GetField(in, &journal)) {
    return {};
  }
  return journal;
}

}  // namespace

pid_t StaleOwner(const std::string& leftover_name) {
  const size_t dot = leftover_name.find_last_of('.');
  if (dot == std::string::npos) return 0;
  const std::string pid = leftover_name.substr(dot + 1);
  if (pid.empty() || pid.size() > 9 ||
      pid.find_first_not_of("0123456789") != std::string::npos) {
    return 0;
  }
  const pid_t owner = static_cast<pid_t>(std::atol(pid.c_str()));
  if (owner <= 0 || owner == ::getpid() || ::kill(owner, 0) == 0 ||
      errno != ESRCH) {
    return 0;
  }
  return owner;
}

CommitJournal::CommitJournal(const std::vector<CommitMember>& members) {
  IDENT_DEMAND(!members.empty());
  journal_ = AbsoluteSibling(members.front().target, "journal");
  std::ostringstream text;
  text << kJournalHeader << '\n';
  for (size_t i = 0; i < members.size(); ++i) {
    const CommitMember& m = members[i];
    PutField(text, m.folder ? "folder" : "file");
    PutField(text, m.target);
    PutField(text, m.temporary);
    PutField(text, m.backup);
    PutField(text, m.earlier ? "1" : "0");
    PutField(text, std::to_string(m.device));
    PutField(text, std::to_string(m.inode));
    if (i > 0) pointers_.push_back(AbsoluteSibling(m.target, "commit"));
  }
  for (const std::string& p : pointers_) {
    PutField(text, "pointer");
    PutField(text, p);
  }
  // Complete or absent: written aside, then renamed.
  const std::string unfinished = AbsoluteSibling(members.front().target,
                                                 "journal-unfinished");
  WriteOrThrow(unfinished, text.str());
  CommitStep();
  if (std::rename(unfinished.c_str(), journal_.c_str()) != 0) {
    ::unlink(unfinished.c_str());
    internal::ThrowInputError(journal_ +
                              ": cannot write the commit journal; nothing "
                              "written");
  }
  std::ostringstream pointer;
  pointer << kPointerHeader << '\n';
  PutField(pointer, journal_);
  for (const std::string& p : pointers_) {
    CommitStep();
    try {
      WriteOrThrow(p, pointer.str());
    } catch (const InputError&) {
      UndoCommit(journal_);  // nothing renamed yet: removes what is written
      throw;
    }
  }
}

CommitJournal::~CommitJournal() {
  if (closed_) return;
  ::unlink(journal_.c_str());
  for (const std::string& p : pointers_) ::unlink(p.c_str());
}

void CommitJournal::Close() {
  CommitStep();
  ::unlink(journal_.c_str());
  closed_ = true;
  for (const std::string& p : pointers_) {
    CommitStep();
    ::unlink(p.c_str());
  }
}

void RecoverInterruptedCommits(const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? "." : p.parent_path();
  const std::string journal = "." + p.filename().string() + ".ident-journal.";
  const std::string pointer = "." + p.filename().string() + ".ident-commit.";
  std::error_code ec;
  std::vector<std::string> journals, pointers;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (StaleOwner(name) == 0) continue;
    if (name.rfind(journal, 0) == 0) journals.push_back(entry.path());
    if (name.rfind(pointer, 0) == 0) pointers.push_back(entry.path());
  }
  for (const std::string& j : journals) UndoCommit(j);
  for (const std::string& q : pointers) {
    const std::string j = PointedJournal(q);
    struct stat st;
    if (!j.empty() && ::lstat(j.c_str(), &st) == 0) UndoCommit(j);
    ::unlink(q.c_str());
  }
}

}  // namespace internal
}  // namespace ident
