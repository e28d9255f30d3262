// Simulated time: integer microseconds, so that periodic timers never drift and
// equal times compare equal on every machine.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace afada {

using SimDuration = std::chrono::microseconds;
using SimTime = std::chrono::microseconds;  // time since the start of the run

// Converts seconds to simulated time; times beyond about 292,000 years do not fit.
inline SimDuration from_seconds(double s) {
  if (!(std::fabs(s) < 9.2e12)) throw std::out_of_range("simulated time out of range");
  return SimDuration(static_cast<std::int64_t>(std::llround(s * 1e6)));
}
inline double to_seconds(SimDuration d) { return static_cast<double>(d.count()) * 1e-6; }

}  // namespace afada
