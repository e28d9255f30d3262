#include "cells/connection_detector.hpp"

namespace afada {

void ConnectionDetector::physical_connect(Direction p) {
  Port& port = ports_[index(p)];
  port.physical = true;
  port.up = false;
}

bool ConnectionDetector::physical_disconnect(Direction p) {
  Port& port = ports_[index(p)];
  const bool was_up = port.up;
  port = Port{};
  return was_up;
}

ConnectionDetector::Heard ConnectionDetector::heard(Direction p, SimTime now) {
  Port& port = ports_[index(p)];
  Heard h;
  if (!port.physical) return h;
  port.last_heard = now;
  h.came_up = !port.up;
  port.up = true;
  if (!check_pending_) {
    check_pending_ = true;
    h.check_at = now + timeout_;
  }
  return h;
}

ConnectionDetector::Checked ConnectionDetector::check(SimTime now) {
  Checked c;
  check_pending_ = false;
  std::optional<SimTime> next;
  for (Direction d : kDirections) {
    Port& port = ports_[index(d)];
    if (!port.up) continue;
    const SimTime deadline = port.last_heard + timeout_;
    if (now >= deadline) {
      port.up = false;
      c.went_down.insert(d);
    } else if (!next || deadline < *next) {
      next = deadline;
    }
  }
  if (next) {
    check_pending_ = true;
    c.check_at = next;
  }
  return c;
}

void ConnectionDetector::restart() {
  for (Port& port : ports_) port = Port{port.physical, false, SimTime{0}};
  check_pending_ = false;
}

SimTime ConnectionDetector::assume_up(SimTime now) {
  for (Port& port : ports_) {
    if (port.physical) port = Port{true, true, now};
  }
  check_pending_ = true;
  return now + timeout_;
}

}  // namespace afada
