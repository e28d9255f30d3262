// SumoApi through libtraci: SUMO (or sumo-gui, possibly under xvfb-run) runs as a
// child process (core/child_process.hpp) and serves TraCI on a free local port. We
// start and reap the child ourselves rather than through libtraci's own start, so
// that closing never waits on a GUI that does not quit: after TraCI's close the
// child gets a few seconds to exit, then its process group is stopped.
#define LIBTRACI 1
#include <fmt/format.h>
#include <libsumo/libtraci.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>

#include "core/child_process.hpp"
#include "sumo/sumo_api_calls.hpp"
#include "sumo_files/programs.hpp"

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
    const int port = free_port();
    ChildSpec spec;
    spec.argv = cmd;
    spec.argv.insert(spec.argv.end(), {"--remote-port", std::to_string(port)});
    spec.env = {{"SUMO_HOME", sumo_home()}};  // for SUMO's XML schemas; the user's wins
    spec.out = ChildOutput::Discard;          // SUMO's chatter; errors stay on stderr
    spec.missing_hint = missing_hint(cmd.front());
    child_.emplace(spec);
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
      if (const std::optional<int> status = child_->try_wait()) {
        child_.reset();
        throw std::runtime_error(fmt::format("{} exited before it served TraCI (status {})", program, *status));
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
    if (!child_) return;
    if (!child_->wait_until(std::chrono::steady_clock::now() + std::chrono::seconds(5))) child_->stop();
    child_.reset();
  }

  std::optional<ChildProcess> child_;
};

}  // namespace

std::unique_ptr<SumoApi> make_traci_api() { return std::make_unique<TraciApi>(); }

}  // namespace afada::sumo
