#include "cells/recompute_pipeline.hpp"

#include <stdexcept>
#include <thread>
#include <utility>

namespace afada {

namespace {
void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

RecomputePipeline::RecomputePipeline(std::size_t cell_count, std::size_t batch, Report report,
                                     std::size_t min_hand_over)
    : batch_(batch),
      min_hand_over_(min_hand_over),
      report_(std::move(report)),
      filling_slot_(cell_count, 0),
      in_flight_slot_(cell_count, 0) {
  if (batch_ == 0 || min_hand_over_ == 0) {
    throw std::invalid_argument("RecomputePipeline: batch and min_hand_over must be at least 1");
  }
  filling_.reserve(4 * batch_);
  in_flight_.reserve(4 * batch_);
}

void RecomputePipeline::compute(Job& job) {
  job.changed = job.table->recompute(job.inputs);
  job.computed = true;
}

void RecomputePipeline::submit(CellId cell, RoutingTable& table, PortInputs inputs, SimTime at) {
  if (filling_slot_[cell.value] != 0) throw std::logic_error("RecomputePipeline::submit: the cell was not settled");
  filling_.push_back(Job{cell, &table, std::move(inputs), at, false, false});
  filling_slot_[cell.value] = 1;
}

// Spins briefly, then yields the core: the side thread may be waiting for it.
void RecomputePipeline::wait_for_side() const {
  for (int i = 0; !side_done_.load(std::memory_order_acquire); ++i) {
    if (i < 256) {
      pause();
    } else {
      std::this_thread::yield();
    }
  }
}

// A report must find the table as its round left it, so a cell's round is never
// recomputed before the one before it is reported; and reports keep the order of
// the rounds. Hence:
//  - a cell whose last round is still queued here (a small floor, or a long batch):
//    everything queued is recomputed and reported now, in order;
//  - one whose last round is with the side thread: waited for; it is reported at
//    the next hand-over, before its next round can be recomputed (only a busy side
//    thread lets this one help, and the wait left it idle until that hand-over).
void RecomputePipeline::settle(CellId cell) {
  if (filling_slot_[cell.value] != 0) {
    wait_for_side();
    report_in_flight();
    for (Job& job : filling_) {
      if (job.computed) continue;
      compute(job);
      ++here_jobs_;
    }
    report(filling_, filling_slot_);
    help_next_ = 0;
  } else if (in_flight_slot_[cell.value] != 0) {
    wait_for_side();
  }
}

bool RecomputePipeline::should_hand_over() {
  // A free side thread takes what there is, once it is worth a hand-over.
  if (filling_.size() < min_hand_over_) return false;
  if (side_done_.load(std::memory_order_acquire)) return true;
  if (filling_.size() >= 4 * batch_) return true;  // enough queued: wait for the side thread (step joins it)
  if (filling_.size() < batch_) return false;
  // The side thread is still at the last batch: recompute a queued round here. Its
  // cell has no round with the side thread (settle waited for it: the side thread
  // has taken no batch since), nor one queued before it.
  for (; help_next_ < filling_.size(); ++help_next_) {
    Job& job = filling_[help_next_];
    if (job.computed) continue;
    compute(job);
    ++here_jobs_;
    ++help_next_;
    return false;
  }
  return false;  // all queued rounds done here: queue on
}

void RecomputePipeline::report(std::vector<Job>& jobs, std::vector<std::uint8_t>& slots) {
  for (const Job& job : jobs) {
    slots[job.cell.value] = 0;
    if (job.changed) report_(job.cell, job.at);
  }
  jobs.clear();
}

void RecomputePipeline::report_in_flight() { report(in_flight_, in_flight_slot_); }

void RecomputePipeline::step(const std::function<void()>& events) {
  if (in_flight_.empty()) {
    side_done_.store(true, std::memory_order_release);
    events();
  } else {
    side_done_.store(false, std::memory_order_release);
    side_.run(
        [this] {
          try {
            for (Job& job : in_flight_) {
              if (job.computed) continue;
              compute(job);
              ++side_jobs_;
            }
          } catch (...) {  // SideThread::run rethrows it; nobody may wait for this batch meanwhile
            side_done_.store(true, std::memory_order_release);
            throw;
          }
          side_done_.store(true, std::memory_order_release);
        },
        events);
  }
  report_in_flight();
  std::swap(in_flight_, filling_);
  std::swap(in_flight_slot_, filling_slot_);  // filling_slot_ is all 0 again: report_in_flight cleared it
  help_next_ = 0;
}

void RecomputePipeline::drain() {
  const auto nothing = [] {};
  step(nothing);  // the batch handed over, if any, is recomputed and reported; the one queued here handed over
  step(nothing);  // and that one
}

}  // namespace afada
