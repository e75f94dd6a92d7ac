#pragma once

namespace ident {

/// Makes SIGINT and SIGTERM end the program cleanly: the temporary files of
/// every AtomicFileWriter still open are removed, one line
/// "<program>: interrupted ..." goes to stderr, and the exit code is 130
/// (SIGINT) or 143 (SIGTERM). Finished outputs are renamed into place with
/// these signals held (see CommitTogether), so an interrupted run leaves
/// either all of its outputs or none.
void InstallInterruptHandler(const char* program);

namespace internal {

/// The registry of temporary files the handler removes (async-signal-safe
/// on the handler's side). Register returns a slot, or -1 when all slots are
/// taken or the path is too long (the file is then not cleaned on a signal).
int RegisterTemporaryFile(const char* path);
void ForgetTemporaryFile(int slot);

/// Tells the handler that the run's outputs are in place, so that a later
/// signal says so instead of claiming to remove them.
void MarkOutputsCommitted();

/// Holds SIGINT and SIGTERM for its lifetime; a signal that arrives
/// meanwhile is delivered when it ends.
class SignalsHeld {
 public:
  SignalsHeld();
  ~SignalsHeld();
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

 private:
  unsigned long saved_[16];  // the previous mask (a sigset_t)
};

}  // namespace internal
}  // namespace ident
