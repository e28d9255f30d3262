// Simulated time: integer microseconds, so that periodic timers never drift and
// equal times compare equal on every machine.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>

namespace afada {

using SimDuration = std::chrono::microseconds;
using SimTime = std::chrono::microseconds;  // time since the start of the run

inline SimDuration from_seconds(double s) {
  return SimDuration(static_cast<std::int64_t>(std::llround(s * 1e6)));
}
inline double to_seconds(SimDuration d) { return static_cast<double>(d.count()) * 1e-6; }

}  // namespace afada
