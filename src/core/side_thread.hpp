// A second thread for one job at a time, run beside the caller's own: the SUMO
// world steps SUMO on the calling thread while the cells' events of the same step
// run here (docs/sumo-backend.md, "Two cores"). The two jobs must not touch the same data, but
// for what they synchronise themselves (atomics); then the results are those of
// running them one after the other.
//
// The hand-over spins, then yields its core, for about a millisecond before it
// sleeps: on this class of virtual machine a sleeping core takes tens of
// microseconds to wake, as long as a whole SUMO step of a small run.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <thread>

namespace afada {

class SideThread {
 public:
  SideThread();
  ~SideThread();
  SideThread(const SideThread&) = delete;
  SideThread& operator=(const SideThread&) = delete;

  // Runs `side` on the side thread while this thread runs `here`, and returns when
  // both have finished. An exception from either is rethrown (here's first).
  void run(const std::function<void()>& side, const std::function<void()>& here);

  // Wall seconds the side thread spent in its jobs, and how many it ran.
  double busy_s() const { return busy_s_; }
  std::uint64_t jobs() const { return jobs_; }

 private:
  enum State : int { kIdle, kWork, kDone, kQuit };  // kIdle only before the first job
  void loop();
  void set(int state);
  // Waits until state_ != `from`; returns the new state.
  int await_change(int from) const;

  std::atomic<int> state_{kIdle};
  const std::function<void()>* job_ = nullptr;  // written before kWork, read after it
  std::exception_ptr failure_;                  // written before kDone
  double busy_s_ = 0.0;                         // written by the side thread before kDone
  std::uint64_t jobs_ = 0;
  std::thread thread_;
};

}  // namespace afada
