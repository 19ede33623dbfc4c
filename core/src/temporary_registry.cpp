// SPDX-License-Identifier: MIT
#include "temporary_registry.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <mutex>

namespace signts::core::detail {
namespace {
inline constexpr int kSlots = 32;
inline constexpr std::size_t kPathMax = 1024;
enum SlotState : int { kFree = 0, kWriting = 1, kLive = 2 };

struct Slot {
  std::atomic<int> state{kFree};
  bool directory = false;  // removed with rmdir, after every file
  char path[kPathMax] = {};
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slot states");

extern "C" void remove_temporaries_on_signal(int sig) {
  for (auto& s : g_slots)
    if (s.state.load() == kLive && !s.directory) ::unlink(s.path);
  for (auto& s : g_slots)
    if (s.state.load() == kLive && s.directory) ::rmdir(s.path);
  ::raise(sig);  // SA_RESETHAND: the default action, once this handler returns
}

void install_handlers() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries_on_signal;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}
}  // namespace

bool register_temporary(const char* path, bool directory) {
  static std::once_flag once;
  std::call_once(once, install_handlers);
  if (std::strlen(path) >= kPathMax) return false;
  for (auto& s : g_slots) {
    int expected = kFree;
    if (!s.state.compare_exchange_strong(expected, kWriting)) continue;
    std::strcpy(s.path, path);
    s.directory = directory;
    s.state.store(kLive);
    return true;
  }
  return false;
}

void unregister_temporary(const char* path) {
  for (auto& s : g_slots) {
    int expected = kLive;
    if (s.state.load() != kLive || std::strcmp(s.path, path) != 0) continue;
    if (s.state.compare_exchange_strong(expected, kWriting)) {  // owned now: nobody else frees it
      s.path[0] = '\0';
      s.state.store(kFree);
      return;
    }
  }
}

}  // namespace signts::core::detail
