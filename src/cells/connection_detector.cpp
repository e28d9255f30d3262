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
  if (suspicion_on()) {
    h.cleared = port.suspected;
    port.suspected = false;
    if (!check_at_ || deadline(port) < *check_at_) {
      check_at_ = deadline(port);
      h.check_at = check_at_;
    }
    return h;
  }
  if (!check_pending_) {
    check_pending_ = true;
    h.check_at = now + timeout_;
  }
  return h;
}

ConnectionDetector::Checked ConnectionDetector::check(SimTime now) {
  if (suspicion_on()) return check_suspicion(now);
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

ConnectionDetector::Checked ConnectionDetector::check_suspicion(SimTime now) {
  Checked c;
  if (!check_at_ || now != *check_at_) return c;  // a check replaced by an earlier one
  check_at_.reset();
  for (Direction d : kDirections) {
    Port& port = ports_[index(d)];
    if (!port.up) continue;
    if (now >= port.last_heard + timeout_) {
      port.up = false;
      port.suspected = false;
      c.went_down.insert(d);
      continue;
    }
    if (!port.suspected && now >= port.last_heard + suspect_after_) {
      port.suspected = true;
      c.suspected.insert(d);
    }
    if (!check_at_ || deadline(port) < *check_at_) check_at_ = deadline(port);
  }
  c.check_at = check_at_;
  return c;
}

bool ConnectionDetector::suspect(Direction p) {
  Port& port = ports_[index(p)];
  if (!suspicion_on() || !port.up || port.suspected) return false;
  port.suspected = true;
  return true;
}

void ConnectionDetector::restart() {
  for (Port& port : ports_) port = Port{port.physical, false, SimTime{0}, false};
  check_pending_ = false;
  check_at_.reset();
}

SimTime ConnectionDetector::assume_up(SimTime now) {
  for (Port& port : ports_) {
    if (port.physical) port = Port{true, true, now, false};
  }
  check_pending_ = true;
  if (!suspicion_on()) return now + timeout_;
  check_at_ = now + suspect_after_;
  return *check_at_;
}

void ConnectionDetector::assume_suspected(DirectionSet s) {
  if (!suspicion_on()) return;
  for (Direction d : kDirections) {
    Port& port = ports_[index(d)];
    port.suspected = port.up && s.contains(d);
  }
}

}  // namespace afada
