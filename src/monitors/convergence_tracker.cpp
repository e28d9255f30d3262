#include "monitors/convergence_tracker.hpp"

// The checker decodes the tables itself; its constants must match the encoding.
static_assert(afada::kNoRoute == 0xFFFF && afada::kNextSelf == 4 && afada::kNextNone == 0xFF);

namespace afada {

ConvergenceTracker::ConvergenceTracker(const CellNetwork& network)
    : network_(network), checker_(network.map(), network.max_diameter()),
      wrong_(network.map().slot_count(), false) {}

void ConvergenceTracker::recheck(CellId cell) {
  const bool was_wrong = wrong_[cell.value];
  bool is_wrong = false;
  if (network_.is_live(cell)) {
    network_.cell(cell)->routing().export_tables(dist_, next_);
    is_wrong = !checker_.is_correct(cell, dist_, next_);
  }
  if (was_wrong == is_wrong) return;
  wrong_[cell.value] = is_wrong;
  if (is_wrong) {
    ++wrong_count_;
  } else if (--wrong_count_ == 0) {
    converged_since_ = network_.now();
  }
}

void ConvergenceTracker::topology_changed() {
  checker_.set_live_cells(network_.live_mask());
  const std::size_t before = wrong_count_;
  for (std::uint32_t v = 0; v < wrong_.size(); ++v) recheck(CellId{v});
  // Still all correct after a change (e.g. a cell nobody routed through): the new
  // state is converged from the change on.
  if (before == 0 && wrong_count_ == 0) converged_since_ = network_.now();
}

void ConvergenceTracker::table_changed(CellId cell) { recheck(cell); }

std::optional<std::string> ConvergenceTracker::first_error() const {
  for (std::uint32_t v = 0; v < wrong_.size(); ++v) {
    if (!wrong_[v]) continue;
    std::vector<std::uint16_t> dist;
    std::vector<std::uint8_t> next;
    network_.cell(CellId{v})->routing().export_tables(dist, next);
    return checker_.find_error(CellId{v}, dist, next);
  }
  return std::nullopt;
}

}  // namespace afada
