// Two-stage connection detection of the AFADA prototype (§IV-B): a physical
// connect/disconnect event per port, and heartbeats for liveness. A port is "up"
// (its neighbour is current) once something was heard on a physically connected
// link, and goes down when the link is unplugged or stays silent for the timeout.
//
// Suspicion (off unless `suspect_after` > 0; beyond the paper, docs/routing.md): an
// up port whose neighbour has been silent for `suspect_after` (shorter than the
// timeout: a missed heartbeat or routing round), or that left a reservation
// unanswered (suspect()), is suspected: still up, but not usable for routing, until
// anything is heard from it again. A port only goes down, and its neighbour's table
// is only forgotten, at the timeout as before, so a neighbour that answers again is
// taken back at once with the table it last sent.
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
  explicit ConnectionDetector(SimDuration timeout, SimDuration suspect_after = SimDuration{0})
      : timeout_(timeout), suspect_after_(suspect_after) {}

  struct Heard {
    bool came_up = false;             // the port was down and is up now
    bool cleared = false;             // the port was suspected and is usable again
    std::optional<SimTime> check_at;  // schedule the cell's timeout check then
  };
  struct Checked {
    DirectionSet went_down;           // silent for the timeout
    DirectionSet suspected;           // silent for suspect_after (suspicion on)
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
  // Returns when to schedule the check (now + timeout; + suspect_after with suspicion).
  SimTime assume_up(SimTime now);
  // Corrupted belief in suspicion: ports in `s` suspected, the others not (a no-op
  // with suspicion off).
  void assume_suspected(DirectionSet s);

  // Evidence that the neighbour at `p` is gone (its reservation went unanswered):
  // suspects an up port at once. Returns whether it was usable (and is no more).
  bool suspect(Direction p);

  bool suspicion_on() const { return suspect_after_ > SimDuration{0}; }
  bool is_up(Direction p) const { return ports_[index(p)].up; }
  // Up and not suspected: the port's neighbour may be routed through.
  bool is_usable(Direction p) const { return ports_[index(p)].up && !ports_[index(p)].suspected; }
  bool is_suspected(Direction p) const { return ports_[index(p)].suspected; }
  bool is_physical(Direction p) const { return ports_[index(p)].physical; }

 private:
  struct Port {
    bool physical = false;
    bool up = false;
    SimTime last_heard{0};
    bool suspected = false;
  };
  Checked check_suspicion(SimTime now);
  SimTime deadline(const Port& port) const {
    return port.last_heard + (port.suspected || !suspicion_on() ? timeout_ : suspect_after_);
  }
  SimDuration timeout_;
  SimDuration suspect_after_;
  std::array<Port, kPortCount> ports_{};
  bool check_pending_ = false;
  // With suspicion, the one check that counts (a later deadline can come earlier
  // when a suspected port is heard again; checks scheduled before are void).
  std::optional<SimTime> check_at_;
};

}  // namespace afada
