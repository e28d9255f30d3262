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

// One timeout check per cell, at the earliest deadline of its ports (a port goes
// down at exactly its last-heard time plus the timeout): four times fewer events
// than a check per port, with the same outcome.
class ConnectionDetector {
 public:
  explicit ConnectionDetector(SimDuration timeout) : timeout_(timeout) {}

  struct Heard {
    bool came_up = false;             // the port was down and is up now
    std::optional<SimTime> check_at;  // schedule the cell's timeout check then
  };
  struct Checked {
    DirectionSet went_down;           // silent for the timeout
    std::optional<SimTime> check_at;  // schedule the next check then
  };

  void physical_connect(Direction p);
  // Returns whether the port was up (and so went down).
  bool physical_disconnect(Direction p);
  // Any message on `p` proves the neighbour alive.
  Heard heard(Direction p, SimTime now);
  // The timeout check scheduled earlier fires.
  Checked check(SimTime now);
  // After a reboot: links stay plugged in, liveness is forgotten (and any check
  // scheduled before is void: the cell's timers died with the crash).
  void restart();
  // Corrupted belief: physically connected ports are taken as up, heard at `now`.
  // Returns when to schedule the check (now + timeout).
  SimTime assume_up(SimTime now);

  bool is_up(Direction p) const { return ports_[index(p)].up; }
  bool is_physical(Direction p) const { return ports_[index(p)].physical; }

 private:
  struct Port {
    bool physical = false;
    bool up = false;
    SimTime last_heard{0};
  };
  SimDuration timeout_;
  std::array<Port, kPortCount> ports_{};
  bool check_pending_ = false;
};

}  // namespace afada
