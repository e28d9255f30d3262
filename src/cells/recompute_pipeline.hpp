// Algorithm 1's recomputes (lines 3-8) on a second core.
//
// A routing round broadcasts the table the cell has (line 2), then rebuilds it from
// the latest tables of its neighbours, captured at that instant. On a floor
// without vehicles (no reservation protocol asks the table), nothing reads the
// rebuilt table before the cell's next round, a routing period later, except the
// monitors that watch it. So the rounds' recomputes are queued in batches: while
// this thread goes on with the events that follow, a side thread recomputes the
// batch handed over last, and once both are done that batch's changes are reported
// in the order of the rounds, each with its round's time. The tables, and every
// report, are exactly those of recomputing each table at its round.
//
// What the caller must ensure:
//  - nothing reads or recomputes a cell's table without settle() first (the cell's
//    own next round, a vehicle's question, a monitor);
//  - drain() before anything else looks at the tables (after a run, before a
//    scripted change of the floor).
// A cell's tables are then touched by one thread at a time. The snapshots they
// share with neighbours are counted atomically, and only written by their owner
// while nobody else holds them (RouteSnapshot).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "cells/routing_table.hpp"
#include "core/side_thread.hpp"
#include "core/sim_time.hpp"

namespace afada {

class RecomputePipeline {
 public:
  // `cell`'s table changed in its round at `at`.
  using Report = std::function<void(CellId cell, SimTime at)>;

  // `batch`: rounds queued before this thread starts to help (at least 1);
  // `min_hand_over`: rounds worth handing over to a free side thread (at least 1).
  RecomputePipeline(std::size_t cell_count, std::size_t batch, Report report, std::size_t min_hand_over = 16);

  // Queues the recompute of `cell`'s round at `at`; settle(cell) must have been
  // called since its previous one (a cell has at most one round queued here).
  void submit(CellId cell, RoutingTable& table, PortInputs inputs, SimTime at);
  // After this, `cell`'s table is the result of its last round, and the cell may
  // queue its next.
  void settle(CellId cell);

  // Runs `events` on this thread while the side thread recomputes the batch handed
  // over by the previous step; reports that batch; hands over what `events` queued.
  // `events` should return once should_hand_over() says so.
  void step(const std::function<void()>& events);
  // Called by `events` before each event: true when the side thread is free and a
  // few rounds are queued, or when four batches are queued (step then waits for
  // it). While it is busy and a batch is queued, helps by recomputing one queued
  // round here instead.
  bool should_hand_over();
  // Every queued recompute done and reported.
  void drain();

  // Rounds recomputed on the side thread, and on this one, so far.
  std::uint64_t side_jobs() const { return side_jobs_; }
  std::uint64_t here_jobs() const { return here_jobs_; }
  double side_busy_s() const { return side_.busy_s(); }

 private:
  struct Job {
    CellId cell;
    RoutingTable* table = nullptr;
    PortInputs inputs;  // held until the job is reported, so released on the caller's thread
    SimTime at;
    bool computed = false;
    bool changed = false;
  };
  static void compute(Job& job);
  void wait_for_side() const;
  // Reports `jobs` (all computed) in order, and empties them and their slots.
  void report(std::vector<Job>& jobs, std::vector<std::uint8_t>& slots);
  void report_in_flight();

  std::size_t batch_;
  std::size_t min_hand_over_;
  Report report_;
  std::vector<Job> filling_;    // queued by this thread's events
  std::vector<Job> in_flight_;  // handed over: the side thread's until side_done_
  // Per cell: 1 while it has a job in filling_ / in_flight_.
  std::vector<std::uint8_t> filling_slot_;
  std::vector<std::uint8_t> in_flight_slot_;
  std::size_t help_next_ = 0;  // the first job of filling_ this thread has not looked at
  std::atomic<bool> side_done_{true};
  std::uint64_t side_jobs_ = 0;
  std::uint64_t here_jobs_ = 0;
  SideThread side_;
};

}  // namespace afada
