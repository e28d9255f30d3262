#include "core/interrupt_handler.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace afada::interrupts {

namespace {

// ---- what the interrupt handler may touch: fixed tables of atomics ---------------

constexpr std::size_t kMaxChildren = 256;
constexpr std::size_t kMaxFolders = 64;

std::atomic<bool> g_interrupted{false};
std::array<std::atomic<pid_t>, kMaxChildren> g_children{};  // live children (= their groups); 0: a free slot

enum FolderState : int { kFree = 0, kClaimed = 1, kLive = 2 };
struct FolderSlot {
  std::atomic<int> state{kFree};
  std::array<char, PATH_MAX> path{};
};
std::array<FolderSlot, kMaxFolders> g_folders;

static_assert(std::atomic<pid_t>::is_always_lock_free && std::atomic<int>::is_always_lock_free &&
                  std::atomic<bool>::is_always_lock_free,
              "the interrupt handler needs lock-free atomics");

}  // namespace

void register_child(pid_t pid) {
  for (auto& slot : g_children) {
    pid_t free = 0;
    if (slot.compare_exchange_strong(free, pid)) return;
  }
  // More live children than slots: this one is not stopped on an interrupt.
}

void unregister_child(pid_t pid) {
  for (auto& slot : g_children) {
    pid_t mine = pid;
    if (slot.compare_exchange_strong(mine, 0)) return;
  }
}

int register_folder(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < g_folders.size(); ++i) {
    int free = kFree;
    if (!g_folders[i].state.compare_exchange_strong(free, kClaimed)) continue;
    std::memcpy(g_folders[i].path.data(), path.c_str(), path.size() + 1);
    g_folders[i].state.store(kLive);
    return static_cast<int>(i);
  }
  return -1;
}

void unregister_folder(int slot) {
  if (slot >= 0) g_folders[static_cast<std::size_t>(slot)].state.store(kFree);
}

namespace {

// ---- the handler: async-signal-safe calls only -----------------------------------

void sleep_ms(long ms) {
  timespec t{0, ms * 1000000L};
  while (::nanosleep(&t, &t) != 0 && errno == EINTR) {
  }
}

// Reads a whole number at `p`, moving `p` past it; -1 if there is none.
long read_number(const char*& p, const char* end) {
  if (p >= end || *p < '0' || *p > '9') return -1;
  long n = 0;
  while (p < end && *p >= '0' && *p <= '9') n = n * 10 + (*p++ - '0');
  return n;
}

// Whether one of the children's groups still has a process that has not ended,
// from /proc/N/stat ("N (name) STATE PPID PGRP ..."): an orphan that has ended
// stays in its group as a zombie until its new parent reaps it, which may take a
// while. Reaps the children that have ended (unless the thread waiting for one
// already did).
bool any_group_alive() {
  bool any = false;
  for (const auto& slot : g_children) {
    const pid_t pid = slot.load();
    if (pid <= 0) continue;
    int status = 0;
    ::waitpid(pid, &status, WNOHANG);
    any = any || ::kill(-pid, 0) == 0;
  }
  if (!any) return false;
  const int proc = ::open("/proc", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (proc < 0) return true;
  bool alive = false;
  alignas(dirent64) char buf[4096];
  for (ssize_t n = 0; !alive && (n = ::getdents64(proc, buf, sizeof buf)) > 0;) {
    for (ssize_t off = 0; !alive && off < n;) {
      const auto* d = reinterpret_cast<const dirent64*>(buf + off);
      off += d->d_reclen;
      if (d->d_name[0] < '1' || d->d_name[0] > '9') continue;
      char path[64] = {};
      const std::size_t len = std::strlen(d->d_name);
      if (len + 6 > sizeof path) continue;
      std::memcpy(path, d->d_name, len);
      std::memcpy(path + len, "/stat", 6);
      const int fd = ::openat(proc, path, O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;
      char stat[512];
      const ssize_t got = ::read(fd, stat, sizeof stat);
      ::close(fd);
      if (got <= 0) continue;
      const char* end = stat + got;
      const char* p = end;
      while (p > stat && p[-1] != ')') --p;  // past the name, which may hold anything
      if (p == stat || end - p < 4) continue;
      const char state = p[1];
      p += 3;
      if (read_number(p, end) < 0 || p >= end) continue;  // PPID
      ++p;
      const long group = read_number(p, end);
      if (state == 'Z' || state == 'X' || group <= 0) continue;
      for (const auto& slot : g_children) {
        if (slot.load() == group) alive = true;
      }
    }
  }
  ::close(proc);
  return alive;
}

void signal_groups(int sig) {
  for (const auto& slot : g_children) {
    const pid_t pid = slot.load();
    if (pid > 0) ::kill(-pid, sig);
  }
}

// rm -r NAME in the folder `at`, with openat, getdents64 and unlinkat. Entries
// removed while the folder is read may be skipped, so it is read again until it
// can be removed (a few times at most).
void remove_tree_at(int at, const char* name, int depth) {
  if (::unlinkat(at, name, 0) == 0 || (errno != EISDIR && errno != EPERM) || depth > 32) return;
  const int fd = ::openat(at, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(dirent64) char buf[4096];
  for (int pass = 0; pass < 4; ++pass) {
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const ssize_t n = ::getdents64(fd, buf, sizeof buf);
      if (n <= 0) break;
      for (ssize_t off = 0; off < n;) {
        const auto* d = reinterpret_cast<const dirent64*>(buf + off);
        off += d->d_reclen;
        const char* entry = d->d_name;
        if (std::strcmp(entry, ".") != 0 && std::strcmp(entry, "..") != 0) remove_tree_at(fd, entry, depth + 1);
      }
    }
    if (::unlinkat(at, name, AT_REMOVEDIR) == 0 || errno != ENOTEMPTY) break;
  }
  ::close(fd);
}

constexpr long kInterruptGraceMs = 3000;

extern "C" void on_interrupt(int sig) {
  const int saved_errno = errno;
  g_interrupted.store(true);
  signal_groups(SIGTERM);
  for (long waited = 0; waited < kInterruptGraceMs && any_group_alive(); waited += 10) sleep_ms(10);
  signal_groups(SIGKILL);
  for (long waited = 0; waited < 1000 && any_group_alive(); waited += 10) sleep_ms(10);
  for (auto& folder : g_folders) {
    if (folder.state.load() == kLive) remove_tree_at(AT_FDCWD, folder.path.data(), 0);
  }
  // SA_RESETHAND put back the default action; the signal is blocked while this
  // handler runs, so unblock it for it to end afada.
  sigset_t set;
  ::sigemptyset(&set);
  ::sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  errno = saved_errno;
  ::_exit(128 + sig);
}

}  // namespace

bool interrupted() { return g_interrupted.load(); }

void install_interrupt_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      // An ignored signal stays ignored (e.g. SIGINT in a background job), and a
      // handler installed by someone else stays theirs.
      if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = on_interrupt;
      ::sigemptyset(&sa.sa_mask);
      for (const int other : {SIGINT, SIGTERM, SIGHUP}) ::sigaddset(&sa.sa_mask, other);
      sa.sa_flags = SA_RESETHAND;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

void park_if_interrupted() {
  if (!g_interrupted.load()) return;
  for (;;) ::pause();
}

}  // namespace afada::interrupts
