// The dynamic environment of the paper's evaluation (§V-A): every period (1 s) each
// correct cell that may fail and holds no vehicle fails with probability p, and
// each failed cell recovers with probability q. A failed cell stops communicating
// and must not be entered (the caller crashes and recovers it).
//
// Every may-fail cell takes one draw per period whether or not a vehicle is on it,
// so two runs with the same seed (AFADA and self-nav, say) see the same random
// process: a vehicle can only mask a failure, never shift the draws of others.
//
// Scripted changes of the same cells (sim/traffic_run.cpp) take a cell out
// of the process's hands: a removed cell, or one a script crashed, neither fails
// nor recovers by the process until the script adds or recovers it again, and it
// comes back correct. Its draws go on meanwhile (and are ignored), so the other
// cells' draws stay as they were.
#pragma once

#include <functional>
#include <map>
#include <vector>

#include "core/event_queue.hpp"
#include "core/ids.hpp"
#include "core/rng.hpp"

namespace afada {

struct FailureParams {
  double p = 0.01;        // per period, that a correct, vehicle-free cell fails (the paper's 0.01)
  double q = 0.05;        // per period, that a failed cell recovers (the paper's 0.01 or 0.05)
  double period_s = 1.0;  // the paper's "every second"
  std::uint64_t seed = 1;
};

struct FailureEvent {
  double t_s;
  Position cell;
  bool failed;  // true: failed; false: recovered
};

class FailureProcess final : private EventHandler {
 public:
  using Occupied = std::function<bool(Position)>;     // a vehicle holds the cell (physical truth)
  using Apply = std::function<void(Position, bool)>;  // make the cell fail (true) or recover (false)

  // `cells`: the cells that may fail, in the order their draws are taken (no
  // repeats: std::invalid_argument).
  FailureProcess(EventQueue& queue, std::vector<Position> cells, const FailureParams& params, Occupied occupied,
                 Apply apply);

  // First draws one period after now.
  void start();
  // The script removes or crashes `p`: the process lets go of it. Returns whether
  // the process had failed it (then it is crashed already). No-op for a cell the
  // process does not draw for, or has let go of.
  bool release(Position p);
  // The script adds or recovers `p`: a correct cell in the process's hands again.
  void take_back(Position p);
  // Failed by the process (and still in its hands).
  bool is_failed(Position p) const;
  // Drawn for and not let go of by a script.
  bool in_hand(Position p) const;
  const std::vector<FailureEvent>& history() const { return history_; }
  std::size_t failed_count() const;

 private:
  void on_event(std::uint64_t a, std::uint64_t b) override;

  EventQueue& queue_;
  std::vector<Position> cells_;
  std::map<Position, std::size_t> index_;
  std::vector<bool> failed_;
  std::vector<bool> released_;  // let go of by a scripted removal or crash
  FailureParams params_;
  Occupied occupied_;
  Apply apply_;
  Rng rng_;
  std::vector<FailureEvent> history_;
};

}  // namespace afada
