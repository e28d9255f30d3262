#include "worlds/failure_process.hpp"

#include <algorithm>
#include <stdexcept>

namespace afada {

FailureProcess::FailureProcess(EventQueue& queue, std::vector<Position> cells, const FailureParams& params,
                               Occupied occupied, Apply apply)
    : queue_(queue),
      cells_(std::move(cells)),
      failed_(cells_.size(), false),
      released_(cells_.size(), false),
      params_(params),
      occupied_(std::move(occupied)),
      apply_(std::move(apply)),
      rng_(params.seed, StreamPurpose::CellFailures) {
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (!index_.emplace(cells_[i], i).second) throw std::invalid_argument("FailureProcess: a cell is listed twice");
  }
  const auto probability = [](double x) { return x >= 0.0 && x <= 1.0; };
  if (!probability(params.p) || !probability(params.q) || !(params.period_s > 0.0)) {
    throw std::invalid_argument("FailureProcess: p and q must be probabilities and the period > 0");
  }
}

void FailureProcess::start() { queue_.schedule_at(queue_.now() + from_seconds(params_.period_s), *this, 0, 0); }

void FailureProcess::on_event(std::uint64_t /*a*/, std::uint64_t /*b*/) {
  const double t = to_seconds(queue_.now());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const double u = rng_.uniform01();  // one draw per cell and period, used or not
    if (released_[i]) continue;
    if (failed_[i]) {
      if (u < params_.q) {
        failed_[i] = false;
        history_.push_back({t, cells_[i], false});
        apply_(cells_[i], false);
      }
    } else if (u < params_.p && !occupied_(cells_[i])) {
      failed_[i] = true;
      history_.push_back({t, cells_[i], true});
      apply_(cells_[i], true);
    }
  }
  queue_.schedule_at(queue_.now() + from_seconds(params_.period_s), *this, 0, 0);
}

bool FailureProcess::release(Position p) {
  const auto it = index_.find(p);
  if (it == index_.end() || released_[it->second]) return false;
  released_[it->second] = true;
  const bool was_failed = failed_[it->second];
  failed_[it->second] = false;
  return was_failed;
}

void FailureProcess::take_back(Position p) {
  const auto it = index_.find(p);
  if (it == index_.end()) return;
  released_[it->second] = false;
  failed_[it->second] = false;
}

bool FailureProcess::is_failed(Position p) const {
  const auto it = index_.find(p);
  return it != index_.end() && failed_[it->second];
}

bool FailureProcess::in_hand(Position p) const {
  const auto it = index_.find(p);
  return it != index_.end() && !released_[it->second];
}

std::size_t FailureProcess::failed_count() const {
  return static_cast<std::size_t>(std::count(failed_.begin(), failed_.end(), true));
}

}  // namespace afada
