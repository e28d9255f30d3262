// Two-stage connection detection of the AFADA prototype (§IV-B): a physical
// connect/disconnect event per port, and heartbeats for liveness. A port is "up"
// (its neighbour is current) once something was heard on a physically connected
// link, and goes down when the link is unplugged or stays silent for the timeout.
#pragma once

#include <array>
#include <optional>

#include "core/ids.hpp"
#include "core/sim_time.hpp"

namespace afada {

class ConnectionDetector {
 public:
  explicit ConnectionDetector(SimDuration timeout) : timeout_(timeout) {}

  struct Change {
    bool port_changed = false;        // the port went up or down
    std::optional<SimTime> check_at;  // schedule a timeout check then
  };

  void physical_connect(Direction p);
  // Returns whether the port was up (and so went down).
  bool physical_disconnect(Direction p);
  // Any message on `p` proves the neighbour alive.
  Change heard(Direction p, SimTime now);
  // A timeout check scheduled earlier fires.
  Change check(Direction p, SimTime now);
  // After a reboot: links stay plugged in, liveness is forgotten.
  void restart();
  // Corrupted belief: physically connected ports are taken as up, heard at `now`;
  // the caller schedules a timeout check for each at now + timeout.
  void assume_up(SimTime now);

  bool is_up(Direction p) const { return ports_[index(p)].up; }
  bool is_physical(Direction p) const { return ports_[index(p)].physical; }

 private:
  struct Port {
    bool physical = false;
    bool up = false;
    bool check_pending = false;
    SimTime last_heard{0};
  };
  SimDuration timeout_;
  std::array<Port, kPortCount> ports_{};
};

}  // namespace afada
