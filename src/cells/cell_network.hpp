// The physical floor: which cells are plugged in and which have crashed, the links
// between adjacent cells, and the channel the cells talk over. It is the world's
// truth that monitors read; the cells themselves only see their messages.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cells/cell.hpp"
#include "cells/recompute_pipeline.hpp"
#include "cells/vehicle_link.hpp"
#include "core/channel.hpp"
#include "core/event_queue.hpp"
#include "core/grid_map.hpp"
#include "core/memory_size.hpp"
#include "worlds/world.hpp"

namespace afada {

struct CellNetworkParams {
  double routing_period_s = 2.0;      // Algorithm 1 period (the prototype's 2 s)
  double heartbeat_period_s = 3.0;    // the prototype's 3 s
  double heartbeat_timeout_s = 10.0;  // the prototype's 10 s
  // Suspicion (cells/connection_detector.hpp): a neighbour silent this long, or that
  // left a reservation unanswered, is routed around at once until it is heard
  // again; between the routing or heartbeat period and the timeout. 0: off (the paper's).
  double suspect_after_s = 0.0;
  std::uint16_t max_diameter = 0;     // D; 0 = default_max_diameter(map)
  ChannelParams channel;              // cell to cell (routing, heartbeats, reservations)
  ChannelParams vehicle_link;         // vehicle to the cell under it and back
  ReservationParams reservation;
  bool corrupt_start = false;                    // boot every cell with garbage state
  RecoveryState recovery = RecoveryState::Keep;  // what a crashed cell keeps
  std::uint64_t seed = 1;
  // 2: the routing rounds' recomputes run on a second core while the events go on
  // (cells/recompute_pipeline.hpp), for runs driven by CellNetwork::run_until on a
  // floor without vehicles. The same results as 1.
  int routing_threads = 1;
  // The ids the tables keep routes to: none, every cell id (Algorithm 1 as the
  // paper has it); else only these (destination-restricted tables,
  // docs/routing.md): only these cells advertise themselves, the others relay.
  // Ids, not cells: a destination may be a cell added at run time.
  std::optional<std::vector<CellId>> destinations;
};

// What is wrong with the timing of connection detection, if anything: the timeout
// must exceed the heartbeat period (else a live neighbour is dropped between two
// heartbeats), and suspect_after_s, when on, must lie above the shorter of the
// routing and heartbeat periods (the longest a live neighbour is silent without
// loss) and below the timeout.
std::optional<std::string> detection_timing_problem(const CellNetworkParams& p);

// D when none is given: twice the map's diameter plus 2, so that routes around
// removed cells up to twice the original diameter stay representable while stale
// entries still die out in O(diameter) rounds. At least 4, at most kMaxDiameterLimit (8190).
std::uint16_t default_max_diameter(int map_diameter);

// D of destination-restricted tables when none is given: default_max_diameter of
// the longest route from any cell to one of `destinations` (one BFS each, where the
// map's diameter takes one from every cell), which is what D bounds for them.
std::uint16_t default_max_diameter(const GridMap& map, const std::optional<std::vector<CellId>>& destinations);

// About the most memory routing on `map` takes, in bytes: every cell keeps tables of
// one 2-byte word per map slot (cells/routing_table.hpp), its current one, up to two
// retired and those still in flight, and the routing checker a copy of the truth of
// the same size (monitors/routing_checker.hpp): 4.5 tables a cell in all, which
// covers the peaks measured on open grids (4.2 to 4.4 at 64x64 and 100x100). With
// `destinations` (restricted tables) a table has one word per destination and one
// more, and what every cell takes besides its tables, measured on their own peaks
// and negligible beside full tables, is added: it dominates small key sets.
double routing_memory_estimate(const GridMap& map, std::optional<std::size_t> destinations = std::nullopt);
// InputError naming `source`, `line` and `what` (the map's role, "map: " in a
// scenario, or empty) unless routing_memory_estimate(map, destinations) fits
// within `limit`: checked before anything else is computed (a BFS from every cell
// for the diameter, say) or allocated.
void check_routing_memory(const GridMap& map, const MemoryLimit& limit, const std::string& source, int line,
                          const std::string& what, std::optional<std::size_t> destinations = std::nullopt);

// Besides the cells and their links, the floor senses vehicle bodies (from the
// world's events) and carries the vehicle link: a vehicle talks to the cell it
// stands on, or to the entry cell it waits at outside.
class CellNetwork final : public CellEnvironment, public VehicleLink, public WorldObserver, private EventHandler {
 public:
  CellNetwork(const GridMap& map, const CellNetworkParams& params, EventQueue& queue);
  CellNetwork(const CellNetwork&) = delete;
  CellNetwork& operator=(const CellNetwork&) = delete;

  // Powers on every cell of the map at the current time.
  void boot();
  // Runs the queue's events up to `until` (EventQueue::run_until), with the
  // recompute pipeline if the parameters ask for it; every table is up to date and
  // every change reported when it returns.
  void run_until(SimTime until);
  // Run-time changes (the scripted events and the failure process): add where there
  // is no cell, remove a cell, crash a working cell, recover a crashed one. The
  // caller makes sure of it; anything else is a bug (std::logic_error).
  void add_cell(Position p);
  void remove_cell(Position p);
  void crash_cell(Position p);
  void recover_cell(Position p);

  // Physical truth.
  bool is_present(CellId id) const { return cells_[id.value] != nullptr; }
  bool is_crashed(CellId id) const { return crashed_[id.value]; }
  bool is_live(CellId id) const { return is_present(id) && !is_crashed(id); }
  std::vector<bool> live_mask() const;
  const Cell* cell(CellId id) const { return cells_[id.value].get(); }

  const GridMap& map() const { return map_; }
  const CellNetworkParams& params() const { return params_; }
  std::uint16_t max_diameter() const { return max_diameter_; }
  const Channel& channel() const { return channel_; }
  std::uint64_t table_changes() const { return table_changes_; }
  // The ids the tables route to, increasing (every id unless params().destinations).
  const std::vector<std::uint32_t>& route_keys() const { return workspace_.keys_by_id(); }
  bool restricted() const { return params_.destinations.has_value(); }

  // The vehicle side: the world whose vehicles the floor senses (this network adds
  // itself as its observer), and each vehicle's end of the link.
  void attach_world(World& world);
  void attach_vehicle(VehicleId v, VehicleEndpoint& endpoint, std::optional<Position> entry) override;
  void set_entry(VehicleId v, Position entry) override;
  void send_from_vehicle(VehicleId v, const VehicleAsk& ask) override;
  const Channel& vehicle_channel() const { return vehicle_channel_; }
  const Channel& reservation_channel() const { return reservation_channel_; }
  // Counts of one message kind, from whichever channel carries it.
  const MessageCounts& counts(MessageKind k) const;
  const ReservationCounters& reservation_stats() const { return reservation_counters_; }

  // Called after a live cell's dist or next changed (for monitors), with the time
  // of the change.
  void set_table_observer(std::function<void(CellId, SimTime)> observer) { observer_ = std::move(observer); }
  // Rounds recomputed on the second core and on the caller's (routing_threads 2).
  std::uint64_t recomputes_beside() const;
  std::uint64_t recomputes_here() const;
  double recompute_side_busy_s() const { return pipeline_ ? pipeline_->side_busy_s() : 0.0; }

  // CellEnvironment
  SimTime now() const override { return queue_.now(); }
  void broadcast(CellId from, DirectionSet ports, CellMessage message) override;
  void set_timer(CellId owner, SimTime at, TimerKind kind) override;
  void recompute_table(CellId cell, RoutingTable& table, PortInputs inputs) override;
  void table_changed(CellId cell) override;
  void send_to_vehicle(CellId from, VehicleId to, const Instruction& instruction) override;
  bool floor_covered(CellId cell) const override { return covered_[cell.value] > 0; }
  Rng& protocol_rng() override { return protocol_rng_; }
  ReservationCounters& reservation_counters() override { return reservation_counters_; }

  // WorldObserver: the floor sensor.
  void on_enter(VehicleId v, Position at) override;
  void on_depart(VehicleId v, Position from, Position to) override;
  void on_arrive(VehicleId v, Position from, Position at) override;
  void on_leave(VehicleId v, Position at) override;

 private:
  // A broadcast's copies that arrive at one instant: delivered by one typed event.
  struct Delivery {
    struct Copy {
      CellId to;
      Direction port;
      std::uint32_t link_to;
      std::uint32_t run_to;
    };
    MessageKind kind = MessageKind::Heartbeat;
    CellId from;
    std::uint32_t link_from = 0;
    CellMessage message;
    std::array<Copy, 2 * kPortCount> copies{};
    std::size_t count = 0;
  };
  void on_event(std::uint64_t a, std::uint64_t b) override;
  void prefetch(std::uint64_t a, std::uint64_t b) const override;
  void deliver(std::size_t slot);
  void fire_timer(std::uint64_t a, std::uint64_t run);
  CellConfig config_for(Position p) const;
  static Channel CellNetwork::*channel_of(MessageKind k);
  void floor_change(Position p, int delta);
  struct VehicleSlot {
    VehicleEndpoint* endpoint = nullptr;
    std::optional<Position> entry;
  };
  void plug_in(Position p);
  void require(Position p, bool ok, const char* change, const char* expected) const;
  std::optional<CellId> neighbour(Position p, Direction d) const;

  const GridMap& map_;
  CellNetworkParams params_;
  std::uint16_t max_diameter_;
  EventQueue& queue_;
  Channel channel_;              // routing tables and heartbeats
  Channel reservation_channel_;  // the same faults, its own draws
  Channel vehicle_channel_;
  TableWorkspace workspace_;
  Rng state_rng_;                             // garbage for corrupted states
  std::vector<std::unique_ptr<Cell>> cells_;  // indexed by CellId; null = no cell
  std::vector<bool> crashed_;
  std::vector<std::uint32_t> link_epoch_;  // bumped when the cell is plugged in or out
  std::vector<std::uint32_t> run_epoch_;   // bumped at every (re)start, crash, removal
  std::vector<Delivery> deliveries_;       // slab; free slots in free_deliveries_
  std::vector<std::size_t> free_deliveries_;
  std::function<void(CellId, SimTime)> observer_;
  void report_change(CellId cell, SimTime at);
  std::unique_ptr<RecomputePipeline> pipeline_;  // routing_threads 2
  bool in_run_until_ = false;                    // the pipeline is used only inside run_until
  std::uint64_t table_changes_ = 0;
  World* world_ = nullptr;
  std::vector<int> covered_;  // vehicle bodies on each floor slot
  std::vector<VehicleSlot> vehicles_;
  Rng protocol_rng_;
  ReservationCounters reservation_counters_;
};

}  // namespace afada
