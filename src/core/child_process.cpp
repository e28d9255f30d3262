#include "core/child_process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string_view>
#include <thread>

extern char** environ;  // NOLINT: POSIX

namespace afada {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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

// A thread that sees a child end, or starts one, while the handler runs leaves the
// rest to the handler (which ends afada) instead of carrying on with a half-stopped
// run.
void park_if_interrupted() {
  if (!g_interrupted.load()) return;
  for (;;) ::pause();
}

// ---- spawning --------------------------------------------------------------------

int status_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 255;
}

std::vector<std::string> environment(const std::vector<std::pair<std::string, std::string>>& overrides) {
  std::vector<std::string> out;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string_view entry(*e);
    const std::string_view name = entry.substr(0, entry.find('='));
    if (std::none_of(overrides.begin(), overrides.end(), [&](const auto& o) { return o.first == name; })) {
      out.emplace_back(entry);
    }
  }
  for (const auto& [name, value] : overrides) out.push_back(name + "=" + value);
  return out;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// Closes both ends of the pipes made for a child that did not start.
struct Pipes {
  std::array<int, 2> out{-1, -1}, err{-1, -1};
  ~Pipes() {
    for (const int fd : {out[0], out[1], err[0], err[1]}) {
      if (fd >= 0) ::close(fd);
    }
  }
};

void make_pipe(std::array<int, 2>& fds, const std::string& name) {
  if (::pipe2(fds.data(), O_CLOEXEC) != 0) {
    throw ChildError(fmt::format("cannot run {}: no pipe ({})", name, std::strerror(errno)));
  }
}

class SpawnSetup {
 public:
  SpawnSetup() {
    ::posix_spawn_file_actions_init(&files);
    ::posix_spawnattr_init(&attr);
  }
  ~SpawnSetup() {
    ::posix_spawn_file_actions_destroy(&files);
    ::posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
  posix_spawn_file_actions_t files;
  posix_spawnattr_t attr;
};

}  // namespace

// ---- ChildProcess ----------------------------------------------------------------

ChildProcess::ChildProcess(const ChildSpec& spec) {
  if (spec.argv.empty() || spec.argv.front().empty()) throw std::invalid_argument("ChildProcess: no program");
  name_ = spec.argv.front();
  if (spec.out == ChildOutput::ToStdout) throw std::invalid_argument("ChildProcess: stdout cannot go to stdout");
  std::error_code ec;
  if (!spec.cwd.empty() && !fs::is_directory(spec.cwd, ec)) {
    throw ChildError(fmt::format("cannot run {}: its working folder {} is not a folder", name_, spec.cwd.string()));
  }
  install_interrupt_handler();

  Pipes pipes;
  SpawnSetup s;
  ::posix_spawn_file_actions_addopen(&s.files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (spec.out == ChildOutput::Discard) {
    ::posix_spawn_file_actions_addopen(&s.files, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  } else if (spec.out == ChildOutput::Capture) {
    make_pipe(pipes.out, name_);
    ::posix_spawn_file_actions_adddup2(&s.files, pipes.out[1], STDOUT_FILENO);
  }
  if (spec.err == ChildOutput::Discard) {
    ::posix_spawn_file_actions_addopen(&s.files, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  } else if (spec.err == ChildOutput::Capture) {
    make_pipe(pipes.err, name_);
    ::posix_spawn_file_actions_adddup2(&s.files, pipes.err[1], STDERR_FILENO);
  } else if (spec.err == ChildOutput::ToStdout) {
    ::posix_spawn_file_actions_adddup2(&s.files, STDOUT_FILENO, STDERR_FILENO);
  }
  if (!spec.cwd.empty()) ::posix_spawn_file_actions_addchdir_np(&s.files, spec.cwd.c_str());

  // Its own process group (stopped as one), no signal blocked, and SIGPIPE back to
  // its default (afada ignores it for TraCI's socket: src/sumo/sumo_api_traci.cpp).
  sigset_t none, defaults;
  ::sigemptyset(&none);
  ::sigemptyset(&defaults);
  ::sigaddset(&defaults, SIGPIPE);
  ::posix_spawnattr_setflags(&s.attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  ::posix_spawnattr_setpgroup(&s.attr, 0);
  ::posix_spawnattr_setsigmask(&s.attr, &none);
  ::posix_spawnattr_setsigdefault(&s.attr, &defaults);

  std::vector<std::string> args = spec.argv;
  std::vector<std::string> env = environment(spec.env);
  std::vector<char*> argv = pointers(args);
  std::vector<char*> envp = pointers(env);
  const std::string& file = spec.program.empty() ? spec.argv.front() : spec.program;
  const int rc = ::posix_spawnp(&pid_, file.c_str(), &s.files, &s.attr, argv.data(), envp.data());
  if (rc != 0) {
    pid_ = -1;
    if (rc == ENOENT) {
      const bool path = file.find('/') != std::string::npos;
      throw ChildError(fmt::format("cannot run {}: {}{}", name_, path ? "no such file" : "not found in PATH",
                                   spec.missing_hint.empty() ? "" : " (" + spec.missing_hint + ")"));
    }
    throw ChildError(fmt::format("cannot run {}: {}", name_, std::strerror(rc)));
  }
  register_child(pid_);
  if (g_interrupted.load()) {  // the handler may have looked at the table before this child was in it
    ::kill(-pid_, SIGKILL);
    park_if_interrupted();
  }
  out_fd_ = std::exchange(pipes.out[0], -1);
  err_fd_ = std::exchange(pipes.err[0], -1);
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : name_(std::move(other.name_)),
      pid_(std::exchange(other.pid_, -1)),
      out_fd_(std::exchange(other.out_fd_, -1)),
      err_fd_(std::exchange(other.err_fd_, -1)),
      status_(other.status_) {}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) stop();
  for (const int fd : {out_fd_, err_fd_}) {
    if (fd >= 0) ::close(fd);
  }
}

int ChildProcess::finish(int wait_status) {
  unregister_child(pid_);
  status_ = status_of(wait_status);
  return *status_;
}

std::optional<int> ChildProcess::try_wait() {
  if (status_ || pid_ <= 0) return status_;
  int st = 0;
  pid_t got = 0;
  do {
    got = ::waitpid(pid_, &st, WNOHANG);
  } while (got < 0 && errno == EINTR);
  park_if_interrupted();
  if (got == pid_) return finish(st);
  if (got < 0) return finish(255 << 8);  // not our child any more: nothing to wait for
  return std::nullopt;
}

int ChildProcess::wait() {
  if (status_ || pid_ <= 0) return status_.value_or(255);
  int st = 0;
  pid_t got = 0;
  do {
    got = ::waitpid(pid_, &st, 0);
  } while (got < 0 && errno == EINTR);
  park_if_interrupted();
  return finish(got == pid_ ? st : 255 << 8);
}

std::optional<int> ChildProcess::wait_until(Clock::time_point deadline) {
  for (;;) {
    if (const auto s = try_wait()) return s;
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(10)));
  }
}

int ChildProcess::stop(std::chrono::milliseconds grace) {
  if (status_ || pid_ <= 0) return status_.value_or(255);
  ::kill(-pid_, SIGTERM);
  if (const auto s = wait_until(Clock::now() + grace)) return *s;
  ::kill(-pid_, SIGKILL);
  return wait();
}

// ---- running to the end ----------------------------------------------------------

ChildResult run_child(const ChildSpec& spec, std::optional<std::chrono::milliseconds> limit) {
  ChildProcess child(spec);
  ChildResult r;
  const auto deadline = limit ? Clock::now() + *limit : Clock::time_point::max();
  std::array<int, 2> fds{child.stdout_fd(), child.stderr_fd()};
  std::array<std::string*, 2> sinks{&r.out, &r.err};
  bool exited = false;
  std::array<char, 65536> buf{};
  while (fds[0] >= 0 || fds[1] >= 0) {
    const auto now = Clock::now();
    if (now >= deadline) {
      r.timed_out = true;
      break;
    }
    std::array<pollfd, 2> p{};
    nfds_t n = 0;
    std::array<std::size_t, 2> which{};
    for (std::size_t i = 0; i < 2; ++i) {
      if (fds[i] < 0) continue;
      p[n] = {fds[i], POLLIN, 0};
      which[n++] = i;
    }
    const auto slice = std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(100));
    const int timeout_ms = exited ? 0 : static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(slice).count());
    const int ready = ::poll(p.data(), n, timeout_ms);
    if (ready < 0 && errno != EINTR) break;
    for (nfds_t k = 0; ready > 0 && k < n; ++k) {
      if ((p[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const std::size_t i = which[k];
      const ssize_t got = ::read(fds[i], buf.data(), buf.size());
      if (got > 0) {
        sinks[i]->append(buf.data(), static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        fds[i] = -1;  // closed with the ChildProcess
      }
    }
    // The child has ended and nothing more is there to read: something it started
    // holds the pipe open; what the child wrote is read.
    if (exited && ready == 0) break;
    if (!exited && child.try_wait()) exited = true;
  }
  if (r.timed_out) {
    r.status = child.stop();
  } else if (const auto s = limit ? child.wait_until(deadline) : std::optional<int>(child.wait())) {
    r.status = *s;
  } else {
    r.timed_out = true;
    r.status = child.stop();
  }
  return r;
}

std::string last_lines(const std::string& text, std::size_t lines, std::size_t max_chars) {
  std::size_t end = text.size();
  while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
  std::size_t start = end;
  for (std::size_t n = 0; start > 0 && n < lines; ++n) {
    const std::size_t nl = text.rfind('\n', start - 1);
    start = nl == std::string::npos ? 0 : nl;
    if (nl == std::string::npos) break;
  }
  if (start < end && text[start] == '\n') ++start;
  if (end - start > max_chars) start = end - max_chars;
  return text.substr(start, end - start);
}

std::string child_failure(const std::string& name, const ChildResult& r,
                          std::optional<std::chrono::milliseconds> limit) {
  std::string what;
  if (r.timed_out) {
    what = limit ? fmt::format("{} was stopped after its time limit of {} s", name,
                               std::chrono::duration<double>(*limit).count())
                 : fmt::format("{} was stopped after its time limit", name);
  } else if (r.status > 128) {
    what = fmt::format("{} was ended by signal {}", name, r.status - 128);
  } else {
    what = fmt::format("{} exited with status {}", name, r.status);
  }
  const std::string tail = last_lines(r.err.empty() ? r.out : r.err);
  return tail.empty() ? what : what + "; it printed:\n" + tail;
}

ChildResult run_checked(const ChildSpec& spec, std::optional<std::chrono::milliseconds> limit) {
  ChildResult r = run_child(spec, limit);
  if (r.timed_out || r.status != 0) throw ChildError(child_failure(spec.argv.front(), r, limit));
  return r;
}

std::optional<fs::path> find_program(const std::string& program) {
  if (program.empty()) return std::nullopt;
  const auto runnable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (program.find('/') != std::string::npos) {
    return runnable(program) ? std::optional<fs::path>(program) : std::nullopt;
  }
  const char* path = std::getenv("PATH");
  const std::string dirs = path != nullptr ? path : "/bin:/usr/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, colon - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (runnable(candidate)) return candidate;
    start = colon + 1;
  }
  return std::nullopt;
}

// ---- ScratchDir ------------------------------------------------------------------

ScratchDir::ScratchDir(const fs::path& parent, const std::string& prefix) {
  install_interrupt_handler();
  std::string pattern = (fs::absolute(parent) / (prefix + "XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error(
        fmt::format("cannot make a scratch folder in {}: {}", parent.string(), std::strerror(errno)));
  }
  path_ = pattern;
  slot_ = register_folder(pattern);
}

ScratchDir::~ScratchDir() {
  unregister_folder(slot_);
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace afada
