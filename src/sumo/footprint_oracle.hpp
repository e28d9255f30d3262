// Our footprint oracle: SUMO's state watched for safety, apart from the world's
// events and the protocol's monitors. After every SUMO step, each vehicle's body
// (edge, lane position, length) gives the cells it covers, and two vehicles
// covering one cell are a collision, next to SUMO's own collision detection
// (--collision.action warn). It reads SUMO through SumoApi alone.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/ids.hpp"
#include "sumo/sumo_api.hpp"
#include "sumo_files/sumo_network.hpp"
#include "sumo/sumo_world_params.hpp"

namespace afada::sumo {

// What SUMO said changed in its last step.
struct StepNews {
  std::vector<std::string> departed, stops_started, stops_ended, arrived;
};

struct SumoSafetyEvent {
  double t_s;
  Position cell;
  std::string first, second;  // SUMO vehicle ids
};

class FootprintOracle {
 public:
  // `cells` and `api` (SUMO's, read after each step) must outlive the oracle.
  FootprintOracle(const NetworkCells& cells, const SumoWorldParams& params, SumoApi& api);

  // A vehicle of ours was given to SUMO: "v<k>" is ours from now on, for every k up
  // to its number (any other id SUMO reports is read in a table of its own).
  void add_ours(VehicleId v);
  // It was resumed at `rest_s` (at rest then): read from the next check on.
  void moving_from(const std::string& id, double rest_s) { read_again(slot_of(id), rest_s); }
  // It was removed from SUMO: gone at once.
  void forget(const std::string& id);

  // After SUMO's step to `t_s`: the cells every body covers, the pairs that share a
  // cell, and SUMO's own collisions.
  void check(double t_s, const StepNews& news);

  // Cell overlaps seen (each pair and cell counted once per episode), SUMO's own
  // collision count, and how many vehicles are in SUMO after the last check.
  const std::vector<SumoSafetyEvent>& overlaps() const { return overlaps_; }
  std::size_t sumo_collisions() const { return sumo_collisions_; }
  std::size_t bodies_in_sumo() const { return bodies_in_sumo_; }

 private:
  // Every vehicle in SUMO, in a slot of its own (slot_of), with the cells its body
  // covers (cell index y * width + x, -1 for none) as last read.
  struct Body {
    std::string id;  // SUMO's
    std::array<int, 2> cells{-1, -1};
    bool in_sumo = false;  // read since SUMO inserted it, and not gone since
    bool moving = false;   // to be read again from read_at_s on
    bool listed = false;   // in moving_
    double read_at_s = 0.0;
    // SUMO's time when it was last known at rest (speed 0), if it is: from then on
    // its speed grows by at most its type's acceleration a step.
    std::optional<double> rest_s;
    // The edge it was on when last read on its lane, and its front's place there
    // (none once read parked off the lane, or gone from SUMO; only for ours).
    std::optional<std::pair<Position, Position>> edge;
    double front_m = 0.0;
  };
  static constexpr std::uint32_t kForeignSlot = 1u << 31;  // from here on: ids that are not ours
  std::uint32_t slot_of(const std::string& id);
  Body& body(std::uint32_t slot);
  void read_again(std::uint32_t slot, std::optional<double> rest_s);  // from the next check on
  double next_read_s(double t_s, std::optional<double> rest_s, double gap_m) const;
  double read_body(std::uint32_t slot, bool was_moving, double t_s);
  void cover(std::uint32_t slot, std::array<int, 2> cells);
  void note_overlaps(double t_s);

  const NetworkCells& cells_;
  const SumoWorldParams params_;
  SumoApi& api_;
  const bool same_edge_if_further_;  // reads_less_than_an_edge_apart
  std::uint32_t ours_ = 0;           // "v<k>" for k below this are ours
  std::vector<Body> bodies_;         // ours, by vehicle number
  std::vector<Body> foreign_bodies_;
  std::unordered_map<std::string, std::uint32_t> foreign_slots_;
  std::size_t bodies_in_sumo_ = 0;
  // The vehicles covering each cell (by cell index), the cells covered by more than
  // one, and the vehicles that move (slots, each once; those no longer moving
  // leave at the next check).
  std::vector<std::vector<std::uint32_t>> covered_by_;
  std::set<int> crowded_;
  std::vector<std::uint32_t> moving_;
  std::set<std::pair<std::pair<std::string, std::string>, Position>> overlapping_;  // standing episodes
  std::vector<SumoSafetyEvent> overlaps_;
  std::size_t sumo_collisions_ = 0;
};

}  // namespace afada::sumo
