// SumoApi through libtraci: SUMO (or sumo-gui, possibly under xvfb-run) runs as a
// child process and serves TraCI on a free local port. We start and reap the child
// ourselves rather than through libtraci's own start, so that closing never waits
// on a GUI that does not quit: after TraCI's close the child gets a few seconds to
// exit, then its process group is terminated.
#define LIBTRACI 1
#include <fcntl.h>
#include <fmt/format.h>
#include <libsumo/libtraci.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "sumo/programs.hpp"
#include "sumo/sumo_api_calls.hpp"

extern char** environ;  // NOLINT: POSIX

namespace afada::sumo {

namespace {

struct Traci {
  using Simulation = libtraci::Simulation;
  using Vehicle = libtraci::Vehicle;
  using VehicleType = libtraci::VehicleType;
  using Route = libtraci::Route;
  using Polygon = libtraci::Polygon;
  using GUI = libtraci::GUI;
};

// A port nobody listens on now (the kernel's choice for port 0).
int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) throw std::runtime_error("no socket for TraCI");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  const bool ok = ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(s);
  if (!ok) throw std::runtime_error("no free port for TraCI");
  return ntohs(a.sin_port);
}

class TraciApi final : public ApiCalls<Traci> {
 public:
  ~TraciApi() override { reap(); }
  Client client() const override { return Client::Traci; }

  void start(const std::vector<std::string>& cmd) override {
    // A SUMO that dies mid-run must give us an error on the socket, not SIGPIPE.
    ::signal(SIGPIPE, SIG_IGN);
    ::setenv("SUMO_HOME", sumo_home().c_str(), 0);  // for SUMO's XML schemas; the user's wins
    const int port = free_port();
    std::vector<std::string> args = cmd;
    args.insert(args.end(), {"--remote-port", std::to_string(port)});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);  // its own group: a launcher's children go with it
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);  // SUMO's chatter; errors stay on stderr
    const int err = posix_spawnp(&child_, argv[0], &files, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    posix_spawnattr_destroy(&attr);
    if (err != 0) {
      child_ = -1;
      throw std::runtime_error(fmt::format("cannot run {}: {}", cmd.front(), std::strerror(err)));
    }
    connect(port, cmd.front());
  }

  void close() override {
    try {
      libtraci::Simulation::close();
    } catch (...) {  // NOLINT(bugprone-empty-catch): the child is reaped either way
    }
    reap();
  }

 private:
  // Tries the port until SUMO listens, or gives up when the child has exited (a
  // SUMO that refused its input) or after a minute.
  void connect(int port, const std::string& program) {
    using namespace std::chrono_literals;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    for (;;) {
      int status = 0;
      if (::waitpid(child_, &status, WNOHANG) == child_) {
        child_ = -1;
        throw std::runtime_error(fmt::format("{} exited before it served TraCI (status {})", program,
                                             WIFEXITED(status) ? WEXITSTATUS(status) : -1));
      }
      try {
        libtraci::Simulation::init(port, 0, "localhost");
        return;
      } catch (const std::exception& e) {
        if (std::chrono::steady_clock::now() > deadline) {
          reap();
          throw std::runtime_error(fmt::format("no TraCI connection to {}: {}", program, e.what()));
        }
      }
      std::this_thread::sleep_for(50ms);
    }
  }

  void reap() {
    if (child_ <= 0) return;
    using namespace std::chrono_literals;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    int status = 0;
    while (::waitpid(child_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(-child_, SIGTERM);
        ::waitpid(child_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(20ms);
    }
    child_ = -1;
  }

  pid_t child_ = -1;
};

}  // namespace

std::unique_ptr<SumoApi> make_traci_api() { return std::make_unique<TraciApi>(); }

}  // namespace afada::sumo
