#include "ident/atomic_file.h"

#include <unistd.h>

#include <cstdio>

#include "ident/error.h"

namespace ident {

AtomicFileWriter::AtomicFileWriter(const std::string& path)
    : path_(path), temporary_(path + ".tmp." + std::to_string(::getpid())) {
  out_.open(temporary_, std::ios::out | std::ios::trunc);
  IDENT_THROW_UNLESS(out_.good(),
                     path,
                     ": cannot create the file (",
                     "is the folder there and writable?)");
  out_.precision(17);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::remove(temporary_.c_str());
  }
}

void AtomicFileWriter::Commit() {
  out_.flush();
  IDENT_THROW_UNLESS(out_.good(), path_, ": write failed");
  out_.close();
  IDENT_THROW_UNLESS(std::rename(temporary_.c_str(), path_.c_str()) == 0,
                     path_,
                     ": cannot move the finished file into place");
  committed_ = true;
}

}  // namespace ident
