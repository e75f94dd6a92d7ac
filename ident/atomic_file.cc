#include "ident/atomic_file.h"

#include <unistd.h>

#include <cstdio>

#include "ident/error.h"
#include "ident/interrupt.h"

namespace ident {

AtomicFileWriter::AtomicFileWriter(const std::string& path)
    : path_(path), temporary_(path + ".tmp." + std::to_string(::getpid())) {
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

void AtomicFileWriter::Install() {
  IDENT_THROW_UNLESS(std::rename(temporary_.c_str(), path_.c_str()) == 0,
                     path_,
                     ": cannot move the finished file into place");
  committed_ = true;
}

void AtomicFileWriter::Commit() { CommitTogether({this}); }

void CommitTogether(std::initializer_list<AtomicFileWriter*> files) {
  CommitTogether(std::vector<AtomicFileWriter*>(files));
}

void CommitTogether(const std::vector<AtomicFileWriter*>& files) {
  for (AtomicFileWriter* file : files) file->Finish();
  const internal::SignalsHeld held;
  for (AtomicFileWriter* file : files) file->Install();
}

}  // namespace ident
