#include "ident/support/internal/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace ident {
namespace {

constexpr int kSlots = 32;
constexpr std::size_t kPathBytes = 4096;

// `claimed` reserves a slot for one writer; `ready` tells the handler that
// its path is complete.
struct Slot {
  std::atomic<bool> claimed{false}, ready{false};
  char path[kPathBytes];
};
Slot g_slots[kSlots];
const char* g_program = "ident";
std::atomic<bool> g_committed{false};

void WriteAll(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t written = ::write(STDERR_FILENO, text, left);
    if (written <= 0) return;
    text += written;
    left -= static_cast<std::size_t>(written);
  }
}

// Only async-signal-safe calls: unlink, write, _exit.
extern "C" void OnInterrupt(int signal) {
  // Files first, then folders (a staging folder is registered after its
  // files are gone from it).
  for (Slot& slot : g_slots) {
    if (slot.ready.load(std::memory_order_acquire)) ::unlink(slot.path);
  }
  for (Slot& slot : g_slots) {
    if (slot.ready.load(std::memory_order_acquire)) ::rmdir(slot.path);
  }
  WriteAll(g_program);
  WriteAll(signal == SIGINT ? ": interrupted (SIGINT)"
                            : ": interrupted (SIGTERM)");
  WriteAll(g_committed.load() ? "; its outputs were already complete\n"
                              : "; unfinished output files removed\n");
  ::_exit(128 + signal);
}

}  // namespace

void InstallInterruptHandler(const char* program) {
  g_program = program;
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

namespace internal {

int RegisterTemporaryFile(const char* path) {
  if (std::strlen(path) >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    // Claim a free slot, fill it, then publish it to the handler.
    bool expected = false;
    if (g_slots[i].claimed.compare_exchange_strong(expected, true)) {
      std::strcpy(g_slots[i].path, path);
      g_slots[i].ready.store(true, std::memory_order_release);
      return i;
    }
  }
  return -1;
}

void MarkOutputsCommitted() { g_committed.store(true); }

void ForgetTemporaryFile(int slot) {
  if (slot < 0) return;
  g_slots[slot].ready.store(false, std::memory_order_release);
  g_slots[slot].claimed.store(false, std::memory_order_release);
}

static_assert(sizeof(sigset_t) <= sizeof(unsigned long[16]),
              "SignalsHeld keeps a sigset_t");

SignalsHeld::SignalsHeld() {
  sigset_t held;
  sigemptyset(&held);
  sigaddset(&held, SIGINT);
  sigaddset(&held, SIGTERM);
  sigprocmask(SIG_BLOCK, &held, reinterpret_cast<sigset_t*>(saved_));
}

SignalsHeld::~SignalsHeld() {
  sigprocmask(SIG_SETMASK, reinterpret_cast<sigset_t*>(saved_), nullptr);
}

}  // namespace internal
}  // namespace ident
