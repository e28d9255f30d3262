#include "sumo/footprint_oracle.hpp"

#include <algorithm>
#include <cmath>

namespace afada::sumo {

FootprintOracle::FootprintOracle(const NetworkCells& cells, const SumoWorldParams& params, SumoApi& api)
    : cells_(cells),
      params_(params),
      api_(api),
      same_edge_if_further_(reads_less_than_an_edge_apart(params)),
      covered_by_(static_cast<std::size_t>(cells.map().width()) * cells.map().height()) {}

void FootprintOracle::add_ours(VehicleId v) { ours_ = std::max(ours_, v.value + 1); }

// Bodies by slot: the vehicles we gave SUMO ("v3") at their number, any other id
// SUMO might report in a table of its own (the oracle reads whatever SUMO has).
std::uint32_t FootprintOracle::slot_of(const std::string& id) {
  if (!foreign_slots_.empty()) {  // an id once foreign stays so
    if (const auto it = foreign_slots_.find(id); it != foreign_slots_.end()) return it->second;
  }
  const std::optional<VehicleId> v = vehicle_of(id);
  const bool canonical = id.size() == 2 || id[1] != '0';  // "v3", not "v03"
  std::uint32_t slot = 0;
  if (v && canonical && v->value < ours_) {
    slot = v->value;
    if (bodies_.size() <= slot) bodies_.resize(slot + 1);
  } else {
    slot = kForeignSlot + static_cast<std::uint32_t>(foreign_bodies_.size());
    foreign_slots_.emplace(id, slot);
    foreign_bodies_.emplace_back();
  }
  Body& b = body(slot);
  if (b.id.empty()) b.id = id;
  return slot;
}

FootprintOracle::Body& FootprintOracle::body(std::uint32_t slot) {
  return slot < kForeignSlot ? bodies_[slot] : foreign_bodies_[slot - kForeignSlot];
}

void FootprintOracle::read_again(std::uint32_t slot, std::optional<double> rest_s) {
  Body& b = body(slot);
  b.moving = true;
  b.read_at_s = 0.0;
  b.rest_s = rest_s;
  if (!b.listed) moving_.push_back(slot);
  b.listed = true;
}

// The earliest step after `t_s` at which a body could have gone `gap_m` further:
// SUMO drives it no faster than its type's top speed, and (its car-following
// model, with the Euler update) gains at most `accel * dt` of speed a step, so a
// body at rest at `rest_s` has after k steps a speed of at most k * accel * dt and
// moves at most that times dt in its k-th step. Without a time of rest, the top
// speed alone bounds it.
double FootprintOracle::next_read_s(double t_s, std::optional<double> rest_s, double gap_m) const {
  const double dt = params_.step_s;
  const double top = params_.max_speed_mps;
  if (!rest_s) return t_s + std::max(0.0, gap_m) / top - 1e-6;
  // Steps since rest (rounded up: a speed bound may be high, never low).
  const auto since = static_cast<std::int64_t>(std::ceil(std::max(0.0, t_s - *rest_s) / dt - 1e-6));
  const double gain = params_.accel * dt;
  double covered = 0.0;
  std::int64_t k = 0;  // steps after t_s: a few dozen at most (a cell and a half)
  while (covered < gap_m - 1e-9) {
    ++k;
    covered += std::min(top, static_cast<double>(since + k) * gain) * dt;
  }
  return t_s + static_cast<double>(k) * dt - 1e-6;
}

// The body in `slot` now covers `cells`: who covers each cell, and which cells are
// covered twice, follow.
void FootprintOracle::cover(std::uint32_t slot, std::array<int, 2> cells) {
  Body& b = body(slot);
  if (!b.in_sumo) ++bodies_in_sumo_;
  b.in_sumo = true;
  if (b.cells == cells) return;
  for (const int cell : b.cells) {
    if (cell < 0) continue;
    std::vector<std::uint32_t>& slots = covered_by_[cell];
    slots.erase(std::remove(slots.begin(), slots.end(), slot), slots.end());
    if (slots.size() < 2) crowded_.erase(cell);
  }
  b.cells = cells;
  for (const int cell : b.cells) {
    if (cell < 0) continue;
    std::vector<std::uint32_t>& slots = covered_by_[cell];
    slots.push_back(slot);
    if (slots.size() >= 2) crowded_.insert(cell);
  }
}

void FootprintOracle::forget(const std::string& id) {
  const std::uint32_t slot = slot_of(id);
  Body& b = body(slot);
  b.moving = false;
  b.edge.reset();  // should it come back (SUMO inserts it again), it is read afresh
  if (!b.in_sumo) return;
  cover(slot, {-1, -1});
  b.in_sumo = false;
  --bodies_in_sumo_;
}

// The cells each vehicle's body covers, from SUMO alone: on edge a->b with its front
// at p, the body [p - length, p] covers a while it reaches below the middle of the
// edge (the cells' border) and b once the front is past it. A vehicle SUMO holds at
// a stop does not move, so only the others are read again: those SUMO inserted or
// ended a stop for, and those we resumed, until SUMO says they began a stop (read
// once more then, at rest); and each of those only from the step at which it
// could have reached the next place where its cover changes.
void FootprintOracle::check(double t_s, const StepNews& news) {
  for (const std::string& id : news.arrived) forget(id);
  // Ours enter at speed 0, and a stop ends at rest; either may have set off within
  // the step just made, so each counts as at rest from the step's start.
  const double step_start_s = t_s - params_.step_s;
  for (const std::string& id : news.departed) {
    const std::uint32_t slot = slot_of(id);
    read_again(slot, slot < kForeignSlot ? std::optional<double>(step_start_s) : std::nullopt);
  }
  for (const std::string& id : news.stops_ended) read_again(slot_of(id), step_start_s);
  for (const std::string& id : news.stops_started) {
    const std::uint32_t slot = slot_of(id);
    Body& b = body(slot);
    if (!b.moving && !b.in_sumo) continue;  // removed in the same step
    const bool was_moving = b.moving;       // else SUMO began a stop for a body it was to hold: read in full
    b.moving = false;
    read_body(slot, was_moving, t_s);
  }
  for (const std::uint32_t slot : moving_) {
    Body& b = body(slot);
    if (b.moving && t_s + 1e-9 >= b.read_at_s) b.read_at_s = read_body(slot, true, t_s);
  }
  std::erase_if(moving_, [this](std::uint32_t slot) {  // those that stopped leave the list
    Body& b = body(slot);
    b.listed = b.moving;
    return !b.moving;
  });
  note_overlaps(t_s);
  sumo_collisions_ += api_.colliding().size() / 2;
}

// Reads a body at `t_s`; returns when it must be read again. Its cover changes only
// where its front passes half the edge or half plus its length, here or on the next
// edge (every edge is one cell long, and a body shorter than half a cell covers
// the same cell on both sides of the junction), and SUMO drives it no faster
// than its type's top speed and speeds it up no faster than its acceleration
// (next_read_s): before it could have got there, nothing can have changed. A
// stop it reaches is read in any case. A body of ours read while it moves, no
// further back on its lane than at its last read, is on the same edge if reads
// come close enough (reads_less_than_an_edge_apart).
double FootprintOracle::read_body(std::uint32_t slot, bool was_moving, double t_s) {
  Body& b = body(slot);
  const std::string& id = b.id;
  const double half = params_.cell_size_m / 2.0;
  const int width = cells_.map().width();
  std::array<int, 2> cells{-1, -1};
  double read_at_s = t_s;  // the next step, if not sooner known
  const std::optional<double> on_lane = api_.lane_position(id);
  std::optional<std::pair<Position, Position>> e;
  if (same_edge_if_further_ && was_moving && b.edge && on_lane && *on_lane >= b.front_m) {
    e = b.edge;
  } else {
    e = parse_edge_id(api_.road(id));
    if (e && !cells_.has_edge(e->first, e->second)) e.reset();  // not a cell edge (cannot happen without internal links)
  }
  // Parked off the lane, SUMO has no lane position for it: it stands where its stop ends.
  const std::optional<double> front = on_lane ? on_lane : api_.stop_end(id);
  b.edge.reset();
  if (e) {
    if (on_lane && slot < kForeignSlot) {
      b.edge = e;
      b.front_m = *on_lane;
    }
    const auto [from, to] = *e;
    if (front && *front - params_.length_m < half) cells[0] = from.y * width + from.x;
    if (front && *front > half) cells[1] = to.y * width + to.x;
    if (front) {
      double gap = params_.cell_size_m + half - *front;
      for (const double mark : {half, half + params_.length_m}) {
        if (mark >= *front) gap = std::min(gap, mark - *front);
      }
      read_at_s = next_read_s(t_s, b.rest_s, gap);
    }
  }
  cover(slot, cells);
  return read_at_s;
}

// The pairs that share a cell now, and those that did not before.
void FootprintOracle::note_overlaps(double t_s) {
  const int width = cells_.map().width();
  std::set<std::pair<std::pair<std::string, std::string>, Position>> now;
  for (const int c : crowded_) {
    std::vector<std::string> ids;
    for (const std::uint32_t slot : covered_by_[c]) ids.push_back(body(slot).id);
    std::sort(ids.begin(), ids.end());
    const Position cell{c % width, c / width};
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = i + 1; j < ids.size(); ++j) {
        const auto key = std::pair{std::pair{ids[i], ids[j]}, cell};
        now.insert(key);
        if (overlapping_.count(key) == 0) overlaps_.push_back({t_s, cell, ids[i], ids[j]});
      }
    }
  }
  overlapping_ = std::move(now);
}

}  // namespace afada::sumo
