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

ConnectionDetector::Change ConnectionDetector::heard(Direction p, SimTime now) {
  Port& port = ports_[index(p)];
  Change c;
  if (!port.physical) return c;
  port.last_heard = now;
  if (!port.up) {
    port.up = true;
    c.port_changed = true;
  }
  if (!port.check_pending) {
    port.check_pending = true;
    c.check_at = now + timeout_;
  }
  return c;
}

ConnectionDetector::Change ConnectionDetector::check(Direction p, SimTime now) {
  Port& port = ports_[index(p)];
  Change c;
  port.check_pending = false;
  if (!port.up) return c;
  if (now - port.last_heard >= timeout_) {
    port.up = false;
    c.port_changed = true;
  } else {
    port.check_pending = true;
    c.check_at = port.last_heard + timeout_;
  }
  return c;
}

void ConnectionDetector::restart() {
  for (Port& port : ports_) port = Port{port.physical, false, false, SimTime{0}};
}

void ConnectionDetector::assume_up(SimTime now) {
  for (Port& port : ports_) {
    if (port.physical) port = Port{true, true, true, now};  // the caller schedules the check
  }
}

}  // namespace afada
