#include "monitors/convergence_tracker.hpp"

// The checker decodes the tables itself; its constants must match the encoding.
static_assert(afada::kNoRoute == 0xFFFF && afada::kNextSelf == 4 && afada::kNextNone == 0xFF);

namespace afada {

ConvergenceTracker::ConvergenceTracker(const CellNetwork& network)
    : network_(network),
      checker_(network.map(), network.max_diameter(), network.params().destinations),
      wrong_(network.map().slot_count(), false),
      wrong_entries_(network.map().slot_count(), 0),
      seen_version_(network.map().slot_count(), 0) {}

void ConvergenceTracker::set_wrong(CellId cell, bool is_wrong, SimTime now) {
  if (wrong_[cell.value] == is_wrong) return;
  wrong_[cell.value] = is_wrong;
  if (is_wrong) {
    if (wrong_count_++ == 0) {
      wrong_since_ = now;
      if (window_.first_converged) ++window_.relapses;
    }
  } else if (--wrong_count_ == 0) {
    converged_since_ = now;
    if (!window_.first_converged) {
      window_.first_converged = now;
    } else {
      window_.wrong_after_first += now - wrong_since_;
    }
  }
}

ConvergenceTracker::Window ConvergenceTracker::window() const {
  Window w = window_;
  if (wrong_count_ > 0 && w.first_converged) w.wrong_after_first += network_.now() - wrong_since_;
  return w;
}

// Checks a cell's whole table.
void ConvergenceTracker::recheck(CellId cell, SimTime now) {
  std::uint32_t wrong = 0;
  if (network_.is_live(cell)) {
    // Key by key: an id that is no key has no entry anywhere (TableWorkspace::restrict_keys).
    const RoutingTable& t = network_.cell(cell)->routing();
    const RouteWord* words = t.published()->words.data();
    for (std::uint32_t slot = 0; slot < t.key_count(); ++slot) {
      wrong += !checker_.entry_ok(cell, t.id_at(slot).value, word_dist(words[slot]), word_next(words[slot]));
    }
    seen_version_[cell.value] = t.published()->version;
  }
  wrong_entries_[cell.value] = wrong;
  set_wrong(cell, wrong != 0, now);
}

void ConvergenceTracker::topology_changed() {
  checker_.set_live_cells(network_.live_mask());
  const SimTime now = network_.now();
  window_ = Window{now, std::nullopt, 0, SimDuration{0}};
  wrong_since_ = now;
  for (std::uint32_t v = 0; v < wrong_.size(); ++v) recheck(CellId{v}, now);
  // Still all correct after a change (e.g. a cell nobody routed through): the new
  // state is converged from the change on.
  if (wrong_count_ == 0) {
    converged_since_ = now;
    window_.first_converged = now;
  }
}

void ConvergenceTracker::table_changed(CellId cell, SimTime at) {
  if (!network_.is_live(cell)) return;
  const RouteSnapshot& s = *network_.cell(cell)->routing().published();
  if (s.version == seen_version_[cell.value]) return;  // same table as last checked
  if (!s.diff_valid || s.base_version != seen_version_[cell.value]) {
    recheck(cell, at);
    return;
  }
  const RoutingTable& table = network_.cell(cell)->routing();
  std::int64_t wrong = wrong_entries_[cell.value];
  for (const RouteChange& c : s.changes) {
    const std::uint32_t k = table.id_at(c.key).value;
    wrong -= !checker_.entry_ok(cell, k, word_dist(c.before), word_next(c.before));
    wrong += !checker_.entry_ok(cell, k, word_dist(c.after), word_next(c.after));
  }
  seen_version_[cell.value] = s.version;
  wrong_entries_[cell.value] = static_cast<std::uint32_t>(wrong);
  set_wrong(cell, wrong != 0, at);
}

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
