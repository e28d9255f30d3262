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

#include "core/interrupt_handler.hpp"

extern char** environ;  // NOLINT: POSIX

namespace afada {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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
  interrupts::install_interrupt_handler();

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
  interrupts::register_child(pid_);
  if (interrupts::interrupted()) {  // the handler may have looked at the table before this child was in it
    ::kill(-pid_, SIGKILL);
    interrupts::park_if_interrupted();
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
  interrupts::unregister_child(pid_);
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
  interrupts::park_if_interrupted();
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
  interrupts::park_if_interrupted();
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
  interrupts::install_interrupt_handler();
  std::string pattern = (fs::absolute(parent) / (prefix + "XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error(
        fmt::format("cannot make a scratch folder in {}: {}", parent.string(), std::strerror(errno)));
  }
  path_ = pattern;
  slot_ = interrupts::register_folder(pattern);
}

ScratchDir::~ScratchDir() {
  interrupts::unregister_folder(slot_);
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace afada
