// The one way afada runs another program (netconvert, sumo, sumo-gui under
// xvfb-run, convert, and its own worker processes): an argument vector handed to
// posix_spawnp, never a command line for a shell, so no character of a path or
// option (quote, space, $, backtick, newline) is ever interpreted. The child gets
// its working folder and extra environment from the spawn itself (file actions,
// an environment block), stdin from /dev/null, and a process group of its own, so
// that everything it starts (xvfb-run's Xvfb, sumo-gui) is stopped with it.
//
// posix_spawn rather than Boost.Process: Debian's Boost 1.74 has Boost.Process v1,
// which forks (a copy of a large libsumo process, with threads) where posix_spawn
// does not, has no working-folder file action, and would still need the process
// group and the interrupt handling below written by hand.
//
// Interrupts: the first child or scratch folder installs a handler for SIGINT,
// SIGTERM and SIGHUP (those not ignored; a handler someone else installed is left
// alone). It stops the live children's groups (SIGTERM, a few seconds' grace, then
// SIGKILL), removes the live scratch folders, and raises the signal again with its
// default action, so that afada ends as it would have. The handler uses only
// async-signal-safe calls on fixed tables.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace afada {

// Where a child's stdout or stderr goes.
enum class ChildOutput {
  Inherit,   // afada's own
  Discard,   // /dev/null
  Capture,   // a pipe: ChildProcess::stdout_fd() or stderr_fd(), read by run_child into ChildResult
  ToStdout,  // stderr only: wherever stdout goes (the shell's 2>&1)
};

struct ChildSpec {
  std::vector<std::string> argv;  // argv[0] first: a program name looked up in PATH, or a path
  std::string program;            // the file to run when it is not argv[0] (e.g. /proc/self/exe)
  std::filesystem::path cwd;      // the child's working folder; empty: afada's
  // Variables set in the child's environment, over afada's own.
  std::vector<std::pair<std::string, std::string>> env;
  ChildOutput out = ChildOutput::Inherit;
  ChildOutput err = ChildOutput::Inherit;
  std::string missing_hint;  // added to the error when the program is not found, e.g. "Debian package sumo"
};

// A program that could not be started, failed, or ran out of time; the message
// names the program.
class ChildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A running child. The destructor stops a child that still runs (its group) and
// reaps it.
class ChildProcess {
 public:
  // Starts the child; ChildError naming the program if it cannot (not found in
  // PATH, not executable, or the working folder is missing).
  explicit ChildProcess(const ChildSpec& spec);
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  // ChildOutput::Capture: the read ends of its stdout and stderr pipes, owned by
  // this object (closed with it); else -1.
  int stdout_fd() const { return out_fd_; }
  int stderr_fd() const { return err_fd_; }

  // Its status once it has ended: the exit code, or 128 + the signal that ended it
  // (as a shell reports it). try_wait() returns nullopt while it runs, and
  // wait_until() if it still runs at `deadline`.
  std::optional<int> try_wait();
  int wait();
  std::optional<int> wait_until(std::chrono::steady_clock::time_point deadline);
  // SIGTERM to its group, up to `grace` for the child to end, then SIGKILL; reaps
  // it and returns its status.
  int stop(std::chrono::milliseconds grace = std::chrono::seconds(3));

 private:
  int finish(int wait_status);

  std::string name_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  std::optional<int> status_;
};

struct ChildResult {
  int status = 0;          // the exit code, or 128 + the signal that ended it
  bool timed_out = false;  // stopped at the time limit
  std::string out;         // stdout (with stderr too for ChildOutput::ToStdout), if captured
  std::string err;         // stderr, if captured
};

// Runs a child to its end and returns its status and captured output. A child
// still running after `limit` is stopped (its group), with timed_out set. Throws
// ChildError only when it cannot start.
ChildResult run_child(const ChildSpec& spec, std::optional<std::chrono::milliseconds> limit = std::nullopt);

// run_child, and ChildError naming the program unless it exited with 0: its exit
// code (or signal, or the time limit) and the last lines of its stderr (of its
// output, when stderr goes there).
ChildResult run_checked(const ChildSpec& spec, std::optional<std::chrono::milliseconds> limit = std::nullopt);

// "netconvert exited with status 1" (or "was stopped by signal 15", or "was
// stopped after the time limit of 600 s"), then the last lines of its output.
std::string child_failure(const std::string& name, const ChildResult& result,
                          std::optional<std::chrono::milliseconds> limit = std::nullopt);

// The last `lines` lines of `text`, at most `max_chars` characters of them.
std::string last_lines(const std::string& text, std::size_t lines = 20, std::size_t max_chars = 4000);

// Where PATH finds `program` (or `program` itself if it names a path and is
// executable); nullopt if nowhere.
std::optional<std::filesystem::path> find_program(const std::string& program);

// A folder of afada's own made with mkdtemp (PARENT/PREFIX plus six random
// characters), removed with all it holds when this object goes, and by the
// interrupt handler when afada is interrupted.
class ScratchDir {
 public:
  ScratchDir(const std::filesystem::path& parent, const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int slot_ = -1;
};

}  // namespace afada
