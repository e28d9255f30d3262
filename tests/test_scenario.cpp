// YAML scenarios: a minimal file and the defaults it gets, named cells, movingai
// .scen vehicles, dynamics and events, and every mistake named by file and line.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/input_error.hpp"
#include "core/movingai_scen.hpp"
#include "sim/scenario.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;

const fs::path kData = AFADA_TEST_DATA_DIR;
const fs::path kSource = AFADA_SOURCE_DIR;

// "map: <open 4x4>" on line 1, so that the line numbers below are easy to count.
const std::string kOpen = "map: open-4x4.map\n";
const std::string kNamed = "map: named-4x4.map\n";  // (1,1) blocked; s (0,0), g (3,3), mid (2,1)
const std::string kOneVehicle = "vehicles:\n  - {start: [0, 0], destinations: [[3, 3]]}\n";

Scenario parse(const std::string& text) { return parse_scenario(text, "t.yaml", kData); }

struct Failure {
  int line = -1;
  std::string what = "no error";
};

Failure failure_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.line(), e.what()};
  }
  return {};
}

Failure failure_of(const std::string& text) {
  return failure_of([&] { parse(text); });
}

bool mentions(const Failure& f, const std::string& part) { return f.what.find(part) != std::string::npos; }

TEST(Scenario, MinimalScenarioGetsTheDefaults) {
  const Scenario s = parse(kOpen + kOneVehicle);
  EXPECT_EQ(s.source, "t.yaml");
  EXPECT_EQ(s.name, "t");  // the file's stem
  EXPECT_EQ(s.map_file, kData / "open-4x4.map");
  EXPECT_EQ(s.map.width(), 4);
  EXPECT_EQ(s.map.height(), 4);
  EXPECT_EQ(s.map.cell_count(), 16U);
  EXPECT_DOUBLE_EQ(s.cell_size_m, 8.0);
  EXPECT_DOUBLE_EQ(s.sumo_step_s, 0.1);
  EXPECT_EQ(s.seed, 1U);
  EXPECT_EQ(s.backend, Backend::Grid);
  for (const Backend b : {Backend::Grid, Backend::Sumo}) EXPECT_EQ(parse_backend(backend_name(b), "--backend"), b);
  EXPECT_THROW(parse_backend("carla", "--backend"), InputError);
  EXPECT_EQ(s.controller, Controller::Afada);
  EXPECT_DOUBLE_EQ(s.duration_s, 3600.0);
  EXPECT_FALSE(s.warmup_s.has_value());  // until routing has converged
  EXPECT_EQ(s.network.reservation.horizon, 1);
  EXPECT_FALSE(s.dynamics.has_value());
  EXPECT_TRUE(s.may_fail.empty());
  EXPECT_TRUE(s.events.empty());
  EXPECT_TRUE(s.scen_file.empty());

  ASSERT_EQ(s.vehicles.size(), 1U);
  const VehicleSpec& v = s.vehicles[0];
  EXPECT_EQ(v.name, "v0");
  EXPECT_EQ(v.start, (Position{0, 0}));
  ASSERT_EQ(v.destinations.size(), 1U);
  EXPECT_EQ(v.destinations[0], (Position{3, 3}));
  EXPECT_FALSE(v.any_order);
  EXPECT_DOUBLE_EQ(v.enter_s, 0.0);
  EXPECT_FALSE(v.from_outside);
  EXPECT_FALSE(v.leave_at_end);
  EXPECT_DOUBLE_EQ(v.dwell_s, 0.0);
  EXPECT_EQ(v.line, 3);

  // The timing the cells and the vehicles share, from the world's defaults.
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, 1.0);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.move_time_max_s, 1.0);
  EXPECT_EQ(s.network.seed, 1U);
  EXPECT_EQ(s.world.seed, 1U);
}

TEST(Scenario, ExplicitFieldsAreRead) {
  const Scenario s =
      parse(kOpen +
            "name: demo\n"
            "cell_size_m: 0.16\n"
            "sumo_step_s: 0.25\n"
            "seed: 42\n"
            "backend: grid\n"
            "controller: self_nav\n"
            "duration_s: 120\n"
            "warmup_s: 15\n"
            "protocol:\n"
            "  random_choice: 0.25\n"
            "  use_window_s: 2\n"
            "  hop_s: 0.3\n"
            "  margin_s: 0.2\n"
            "  ask_timeout_s: 0.7\n"
            "routing: {period_s: 1.5, heartbeat_s: 2, timeout_s: 7, max_diameter: 7, recovery: corrupt}\n"
            "channel: {latency_s: 0.01, jitter_s: 0.02, loss: 0.1, duplication: 0.05}\n"
            "vehicle_link: {loss: 0.2}\n"
            "world: {move_time_s: 2, jitter_s: 0.5}\n" +
            kOneVehicle);
  EXPECT_EQ(s.name, "demo");
  EXPECT_DOUBLE_EQ(s.cell_size_m, 0.16);
  EXPECT_DOUBLE_EQ(s.sumo_step_s, 0.25);
  EXPECT_EQ(s.seed, 42U);
  EXPECT_EQ(s.controller, Controller::SelfNav);
  EXPECT_DOUBLE_EQ(s.duration_s, 120.0);
  ASSERT_TRUE(s.warmup_s.has_value());
  EXPECT_DOUBLE_EQ(*s.warmup_s, 15.0);
  const ReservationParams& r = s.network.reservation;
  EXPECT_DOUBLE_EQ(r.random_choice, 0.25);
  EXPECT_DOUBLE_EQ(r.timing.use_window_s, 2.0);
  EXPECT_DOUBLE_EQ(r.timing.hop_s, 0.3);
  EXPECT_DOUBLE_EQ(r.timing.margin_s, 0.2);
  EXPECT_DOUBLE_EQ(s.vehicle.ask_timeout_s, 0.7);
  EXPECT_DOUBLE_EQ(s.network.routing_period_s, 1.5);
  EXPECT_DOUBLE_EQ(s.network.heartbeat_period_s, 2.0);
  EXPECT_DOUBLE_EQ(s.network.heartbeat_timeout_s, 7.0);
  EXPECT_EQ(s.network.max_diameter, 7);
  EXPECT_EQ(s.network.recovery, RecoveryState::Corrupt);
  EXPECT_DOUBLE_EQ(s.network.channel.latency_s, 0.01);
  EXPECT_DOUBLE_EQ(s.network.channel.latency_jitter_s, 0.02);
  EXPECT_DOUBLE_EQ(s.network.channel.loss, 0.1);
  EXPECT_DOUBLE_EQ(s.network.channel.duplication, 0.05);
  EXPECT_DOUBLE_EQ(s.network.vehicle_link.loss, 0.2);
  EXPECT_DOUBLE_EQ(s.network.vehicle_link.latency_s, ChannelParams{}.latency_s);
  EXPECT_DOUBLE_EQ(s.world.move_duration_s, 2.0);
  EXPECT_DOUBLE_EQ(s.world.move_jitter_s, 0.5);

  // The longest move is the world's, and the vehicles use the cells' timing.
  EXPECT_DOUBLE_EQ(r.timing.move_time_max_s, 2.5);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.move_time_max_s, r.timing.move_time_max_s);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.use_window_s, r.timing.use_window_s);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.hop_s, r.timing.hop_s);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.margin_s, r.timing.margin_s);
  // One seed for everything.
  EXPECT_EQ(s.network.seed, 42U);
  EXPECT_EQ(s.world.seed, 42U);

  EXPECT_FALSE(parse(kOpen + "warmup_s: converged\n" + kOneVehicle).warmup_s.has_value());
}

TEST(Scenario, ReservationStyleSetsTheHorizon) {
  EXPECT_EQ(parse(kOpen + "protocol: {reservation: single}\n" + kOneVehicle).network.reservation.horizon, 1);
  EXPECT_EQ(parse(kOpen + "protocol: {reservation: multi}\n" + kOneVehicle).network.reservation.horizon, 4);
  EXPECT_EQ(parse(kOpen + "protocol: {reservation: multi, horizon: 8}\n" + kOneVehicle).network.reservation.horizon, 8);
  // A horizon alone means multi-step reservation.
  EXPECT_EQ(parse(kOpen + "protocol: {horizon: 3}\n" + kOneVehicle).network.reservation.horizon, 3);
}

// Multi-step drives through what it holds, except onto cells that may fail before
// the vehicle gets there: off by default then, and refused when asked for.
TEST(Scenario, MultiStepDrivesThroughUnlessCellsMayFail) {
  const auto& rp = [](const Scenario& s) { return s.network.reservation; };
  EXPECT_FALSE(rp(parse(kOpen + kOneVehicle)).drive_through);
  const Scenario multi = parse(kOpen + "protocol: {reservation: multi}\n" + kOneVehicle);
  EXPECT_TRUE(rp(multi).drive_through);
  EXPECT_TRUE(multi.vehicle.drive_through);
  EXPECT_FALSE(rp(parse(kOpen + "protocol: {reservation: multi, drive_through: false}\n" + kOneVehicle)).drive_through);
  const Scenario failing = parse(kOpen + "protocol: {reservation: multi}\ndynamics: {p: 0.1}\n" + kOneVehicle);
  EXPECT_FALSE(rp(failing).drive_through);
  EXPECT_FALSE(failing.vehicle.drive_through);
  EXPECT_THROW(parse(kOpen + "protocol: {reservation: multi, drive_through: true}\n"
                     "events:\n  - {t_s: 5, crash: [2, 2]}\n" + kOneVehicle),
               InputError);
}

TEST(Scenario, FinalizeFollowsAChangedSeed) {
  // What `afada run --seed` does: change the seed, finalize again.
  Scenario s = parse(kNamed + "dynamics: {p: 0.1}\n" + "vehicles:\n  - {start: s, destinations: [g]}\n");
  s.seed = 7;
  s.world.move_jitter_s = 0.25;
  finalize_scenario(s);
  EXPECT_EQ(s.network.seed, 7U);
  EXPECT_EQ(s.world.seed, 7U);
  ASSERT_TRUE(s.dynamics.has_value());
  EXPECT_EQ(s.dynamics->seed, 7U);
  EXPECT_DOUBLE_EQ(s.network.reservation.timing.move_time_max_s, 1.25);
  EXPECT_DOUBLE_EQ(s.vehicle.timing.move_time_max_s, 1.25);
}

TEST(Scenario, NamedCellsOfAnAfadaMap) {
  const Scenario s = parse(kNamed +
                           "vehicles:\n"
                           "  - name: robot\n"
                           "    start: s\n"
                           "    destinations: [g, mid, [0, 3]]\n"
                           "    order: any\n"
                           "    leave: true\n"
                           "    dwell_s: 4\n"
                           "  - {start: g, destinations: [s]}\n");
  ASSERT_EQ(s.vehicles.size(), 2U);
  const VehicleSpec& a = s.vehicles[0];
  EXPECT_EQ(a.name, "robot");
  EXPECT_EQ(a.start, (Position{0, 0}));
  ASSERT_EQ(a.destinations.size(), 3U);
  EXPECT_EQ(a.destinations[0], (Position{3, 3}));
  EXPECT_EQ(a.destinations[1], (Position{2, 1}));
  EXPECT_EQ(a.destinations[2], (Position{0, 3}));
  EXPECT_TRUE(a.any_order);
  EXPECT_TRUE(a.leave_at_end);
  EXPECT_DOUBLE_EQ(a.dwell_s, 4.0);
  EXPECT_EQ(a.line, 3);
  EXPECT_EQ(s.vehicles[1].name, "v1");
  EXPECT_EQ(s.vehicles[1].start, (Position{3, 3}));
  EXPECT_EQ(s.vehicles[1].line, 9);
}

TEST(Scenario, ReadScenarioResolvesPathsFromItsFolder) {
  const fs::path file = kSource / "scenarios" / "reconfigurable.yaml";
  const Scenario s = read_scenario(file);
  EXPECT_EQ(s.source, file.string());
  EXPECT_EQ(s.name, "reconfigurable");
  EXPECT_EQ(s.map_file, file.parent_path() / "../networks/reconfigurable.map");
  EXPECT_EQ(s.map.width(), 5);
  EXPECT_EQ(s.duration_s, 300.0);
  ASSERT_EQ(s.events.size(), 3U);
  EXPECT_EQ(s.events[0].kind, ScriptedEvent::Kind::Add);
  EXPECT_EQ(s.events[0].cell, (Position{3, 1}));
  EXPECT_DOUBLE_EQ(s.events[0].t_s, 10.0);
  EXPECT_EQ(s.events[2].kind, ScriptedEvent::Kind::Remove);
  ASSERT_EQ(s.vehicles.size(), 1U);
  const VehicleSpec& v = s.vehicles[0];
  EXPECT_EQ(v.name, "robot");
  EXPECT_EQ(v.start, (Position{0, 1}));  // s
  ASSERT_EQ(v.destinations.size(), 2U);
  EXPECT_EQ(v.destinations[0], (Position{4, 1}));  // g
  EXPECT_EQ(v.destinations[1], (Position{0, 1}));
  EXPECT_DOUBLE_EQ(v.dwell_s, 30.0);

  const Failure missing = failure_of([] { read_scenario("/nonexistent/none.yaml"); });
  EXPECT_TRUE(mentions(missing, "none.yaml")) << missing.what;
  EXPECT_TRUE(mentions(missing, "cannot open the scenario file")) << missing.what;
}

TEST(Scenario, VehiclesFromAMovingAiScen) {
  const fs::path networks = kSource / "networks";
  const Scenario s = parse_scenario(
      "map: random-32-32-10.map\nscen: {file: random-32-32-10-random-1.scen, agents: 5}\n", "b.yaml", networks);
  EXPECT_EQ(s.scen_file, (networks / "random-32-32-10-random-1.scen").string());
  const MovingAiScen scen = MovingAiScen::read(networks / "random-32-32-10-random-1.scen");
  ASSERT_EQ(s.vehicles.size(), 5U);
  for (std::size_t i = 0; i < 5; ++i) {
    const VehicleSpec& v = s.vehicles[i];
    EXPECT_EQ(v.name, fmt::format("a{}", i));
    EXPECT_EQ(v.start, scen.tasks[i].start) << i;
    ASSERT_EQ(v.destinations.size(), 1U);
    EXPECT_EQ(v.destinations[0], scen.tasks[i].goal) << i;
    EXPECT_FALSE(v.from_outside);
    EXPECT_EQ(v.line, 2);
  }
  EXPECT_EQ(s.vehicles[0].start, (Position{11, 6}));
  EXPECT_EQ(s.vehicles[0].destinations[0], (Position{7, 18}));

  const Failure f =
      failure_of([&] { parse_scenario("map: random-32-32-10.map\nscen: {agents: 5}\n", "b.yaml", networks); });
  EXPECT_EQ(f.line, 2);
  EXPECT_TRUE(mentions(f, "scen: needs file and agents")) << f.what;
}

TEST(Scenario, DynamicsCells) {
  const std::string v = "vehicles:\n  - {start: s, destinations: [g]}\n";
  // Absent or 'map': the map's may-fail cells, in map order.
  for (const std::string dyn : {"dynamics: {p: 0.02, q: 0.1, period_s: 2}\n", "dynamics: {cells: map}\n"}) {
    const Scenario s = parse(kNamed + "seed: 9\n" + dyn + v);
    ASSERT_TRUE(s.dynamics.has_value()) << dyn;
    ASSERT_EQ(s.may_fail.size(), 2U) << dyn;
    EXPECT_EQ(s.may_fail[0], (Position{1, 2}));
    EXPECT_EQ(s.may_fail[1], (Position{2, 2}));
    EXPECT_EQ(s.dynamics->seed, 9U);
  }
  const Scenario p = parse(kNamed + "dynamics: {p: 0.02, q: 0.1, period_s: 2}\n" + v);
  EXPECT_DOUBLE_EQ(p.dynamics->p, 0.02);
  EXPECT_DOUBLE_EQ(p.dynamics->q, 0.1);
  EXPECT_DOUBLE_EQ(p.dynamics->period_s, 2.0);
  const Scenario d = parse(kNamed + "dynamics: {}\n" + v);
  EXPECT_DOUBLE_EQ(d.dynamics->p, FailureParams{}.p);
  EXPECT_DOUBLE_EQ(d.dynamics->q, FailureParams{}.q);

  // A list: those cells, in the given order, names allowed.
  const Scenario list = parse(kNamed + "dynamics:\n  cells: [[3, 0], mid, [0, 2]]\n" + v);
  ASSERT_EQ(list.may_fail.size(), 3U);
  EXPECT_EQ(list.may_fail[0], (Position{3, 0}));
  EXPECT_EQ(list.may_fail[1], (Position{2, 1}));
  EXPECT_EQ(list.may_fail[2], (Position{0, 2}));

  // 'all': every cell of the map, in map order.
  const Scenario all = parse(kNamed + "dynamics: {cells: all}\n" + v);
  EXPECT_EQ(all.may_fail.size(), 15U);
  EXPECT_EQ(all.may_fail.front(), (Position{0, 0}));
  EXPECT_EQ(all.may_fail[5], (Position{2, 1}));  // (1,1) has no cell
  EXPECT_EQ(all.may_fail.back(), (Position{3, 3}));
  EXPECT_TRUE(parse(kOpen + "dynamics: {}\n" + kOneVehicle).may_fail.empty());  // movingai: none may fail

  const Failure blocked = failure_of(kNamed + "dynamics:\n  cells:\n    - [0, 0]\n    - [1, 1]\n" + v);
  EXPECT_EQ(blocked.line, 5);
  EXPECT_TRUE(mentions(blocked, "(1,1) is not a cell of the map")) << blocked.what;
  const Failure twice = failure_of(kNamed + "dynamics:\n  cells:\n    - [0, 0]\n    - s\n" + v);
  EXPECT_EQ(twice.line, 5);
  EXPECT_TRUE(mentions(twice, "listed twice")) << twice.what;
  const Failure word = failure_of(kNamed + "dynamics:\n  cells: some\n" + v);
  EXPECT_EQ(word.line, 3);
  EXPECT_TRUE(mentions(word, "dynamics.cells")) << word.what;
}

TEST(Scenario, EventsAreSortedAndValidated) {
  const std::string v = "vehicles:\n  - {start: s, destinations: [[1, 1]]}\n";  // (1,1) only once added
  const Scenario s = parse(kNamed +
                           "events:\n"
                           "  - {t_s: 20, remove: mid}\n"
                           "  - {t_s: 5, add: [1, 1]}\n"
                           "  - {t_s: 10, crash: [1, 1]}\n"
                           "  - {t_s: 12, recover: [1, 1]}\n" +
                           v);
  ASSERT_EQ(s.events.size(), 4U);
  EXPECT_EQ(s.events[0].kind, ScriptedEvent::Kind::Add);
  EXPECT_DOUBLE_EQ(s.events[0].t_s, 5.0);
  EXPECT_EQ(s.events[0].line, 4);
  EXPECT_EQ(s.events[1].kind, ScriptedEvent::Kind::Crash);
  EXPECT_EQ(s.events[2].kind, ScriptedEvent::Kind::Recover);
  EXPECT_EQ(s.events[3].kind, ScriptedEvent::Kind::Remove);
  EXPECT_EQ(s.events[3].cell, (Position{2, 1}));
  EXPECT_EQ(s.events[3].line, 3);

  // Removing a cell that is not there.
  const Failure none = failure_of(kNamed + "events:\n  - {t_s: 1, remove: [0, 0]}\n  - {t_s: 5, remove: [1, 1]}\n" +
                                  "vehicles:\n  - {start: s, destinations: [g]}\n");
  EXPECT_EQ(none.line, 4);
  EXPECT_TRUE(mentions(none, "expected a cell at (1,1)")) << none.what;
  // Adding a cell where there is one; recovering a working cell.
  EXPECT_TRUE(mentions(failure_of(kNamed + "events:\n  - {t_s: 1, add: g}\n" + v), "expected no cell at (3,3)"));
  EXPECT_TRUE(
      mentions(failure_of(kNamed + "events:\n  - {t_s: 1, recover: g}\n" + v), "expected a crashed cell at (3,3)"));
  const Failure two = failure_of(kNamed + "events:\n  - {t_s: 1, add: [1, 1], crash: g}\n" + v);
  EXPECT_EQ(two.line, 3);
  EXPECT_TRUE(mentions(two, "exactly one of add, remove, crash, recover")) << two.what;
  const Failure no_time = failure_of(kNamed + "events:\n  - {add: [1, 1]}\n" + v);
  EXPECT_EQ(no_time.line, 3);
  EXPECT_TRUE(mentions(no_time, "needs t_s")) << no_time.what;
}

TEST(Scenario, LateVehiclesComeFromOutside) {
  const Scenario s = parse(kOpen +
                           "vehicles:\n"
                           "  - {start: [0, 0], destinations: [[3, 3]]}\n"
                           "  - {start: [0, 0], destinations: [[3, 2]], enter_s: 5}\n"
                           "  - {start: [1, 0], destinations: [[3, 1]], enter_s: 2, outside: false}\n"
                           "  - {start: [2, 0], destinations: [[3, 0]], outside: true}\n"
                           "  - {start: [2, 0], destinations: [[2, 3]], outside: true}\n");
  ASSERT_EQ(s.vehicles.size(), 5U);
  EXPECT_FALSE(s.vehicles[0].from_outside);
  EXPECT_TRUE(s.vehicles[1].from_outside);  // shares its start, but only arrives later
  EXPECT_DOUBLE_EQ(s.vehicles[1].enter_s, 5.0);
  EXPECT_TRUE(s.vehicles[2].from_outside);  // enter_s > 0 wins over outside: false
  EXPECT_TRUE(s.vehicles[3].from_outside);
  EXPECT_DOUBLE_EQ(s.vehicles[3].enter_s, 0.0);
  EXPECT_TRUE(s.vehicles[4].from_outside);  // two may wait at one entry
}

struct BadCase {
  std::string text;
  int line;
  std::string says;
};

TEST(Scenario, MistakesNameTheLine) {
  const std::vector<BadCase> cases{
      {kOpen + "sead: 3\n" + kOneVehicle, 2, "scenario: unknown key 'sead' (expected one of: name, map,"},
      {kOpen + "protocol:\n  reservation: multi\n  horizn: 3\n" + kOneVehicle, 4, "protocol: unknown key 'horizn'"},
      {kOpen + "channel:\n  latency_s: 0.01\n  loss: 1.5\n" + kOneVehicle, 4, "loss: expected a number in [0, 0.99]"},
      {kOpen + "vehicles:\n  - start: [0, 0]\n    destinations: [[3, 3]]\n    speed: 2\n", 5,
       "vehicles: unknown key 'speed'"},
      {kOpen + "seed: abc\n" + kOneVehicle, 2, "seed: expected a whole number"},
      {kOpen + "sumo_step_s: 2\n" + kOneVehicle, 2, "sumo_step_s: expected a number in [0.01, 1]"},
      {kOpen + "sumo_step_s: 0.0125\n" + kOneVehicle, 2, "sumo_step_s: expected whole milliseconds"},
      {kOpen + "seed: 1.5\n" + kOneVehicle, 2, "seed: expected a whole number"},
      {kOpen + "duration_s: soon\n" + kOneVehicle, 2, "duration_s: expected a number"},
      {kOpen + "controller: human\n" + kOneVehicle, 2, "controller: 'human' is not one of: afada, self_nav"},
      {kOpen + "vehicles:\n  - {start: [0, 0], destinations: [[3, 3]], leave: maybe}\n", 3,
       "leave: expected true or false"},
      {"seed: 3\n" + kOneVehicle, 1, "'map' (the map file) is required"},
      {kOpen + "seed: 3\n", 1, "no vehicles"},
      {kOpen + "vehicles: []\n", 1, "no vehicles"},
      {kOpen + "vehicles:\n  - name: a\n    start: [9, 0]\n    destinations: [[3, 3]]\n", 4,
       "start: (9,0) is outside the 4x4 map"},
      {kOpen + "vehicles:\n  - {start: [-1, 0], destinations: [[3, 3]]}\n", 3, "start: expected a number in [0, "},
      {kOpen + "vehicles:\n  - {start: [0.5, 0], destinations: [[3, 3]]}\n", 3, "start: expected whole x and y"},
      {kOpen + "vehicles:\n  - {destinations: [[3, 3]]}\n", 3, "each vehicle needs a start"},
      {kOpen + "vehicles:\n  - {start: [0, 0]}\n", 3, "each vehicle needs a list of destinations"},
      {kOpen + "vehicles:\n  - {start: [0, 0], destinations: [[3, 4]]}\n", 3,
       "destinations: (3,4) is outside the 4x4 map"},
      {kNamed + "vehicles:\n  - {start: g, destinations: [s]}\n  - name: b\n    start: [1, 1]\n"
                "    destinations: [g]\n",
       4, "vehicle b: start (1,1) is not a cell of the map"},
      {kOpen + "vehicles:\n  - {start: [0, 0], destinations: [[3, 3]]}\n  - {name: b, start: [3, 3], destinations: "
               "[[1, 1]]}\n  - {name: c, start: [0, 0], destinations: [[2, 2]]}\n",
       5, "vehicles v0 and c both start on (0,0)"},
      {kNamed + "vehicles:\n  - {start: s, destinations: [g]}\n  - name: b\n    start: g\n"
                "    destinations: [s, [1, 1]]\n",
       4, "vehicle b: destination (1,1) is not a cell of the map, nor added by an event"},
      {kOpen + "protocol:\n  reservation: single\n  horizon: 3\n" + kOneVehicle, 4,
       "horizon: only for 'reservation: multi'"},
      {kOpen + "protocol:\n  drive_through: true\n" + kOneVehicle, 3,
       "drive_through: only with multi-step reservation"},
      {kOpen + "protocol:\n  reservation: multi\n  horizon: 1\n" + kOneVehicle, 4,
       "horizon: expected a whole number in [2, 64]"},
      {kOpen + "protocol: {reservation: many}\n" + kOneVehicle, 2, "reservation: 'many' is not one of: multi, single"},
      {kOpen + "seed: 1\nname: a: b\n" + kOneVehicle, 3, "not valid YAML"},
      {kOpen + "vehicles: [\n", 3, "not valid YAML"},
      {kNamed + "vehicles:\n  - name: a\n    start: s\n    destinations: [g, nowhere]\n", 5,
       "destinations: the map has no cell named 'nowhere'"},
      {kOpen + "vehicles:\n  - {start: s, destinations: [[3, 3]]}\n", 3, "start: the map has no cell named 's'"},
      {kOpen + "world: 3\n" + kOneVehicle, 2, "world: expected a mapping"},
      {kOpen + "events: {t_s: 3}\n" + kOneVehicle, 2, "events: expected a list"},
      {kOpen + "seed: 99999999999999999999\n" + kOneVehicle, 2,
       "seed: expected a whole number in [0, 9223372036854775807]"},
      {kOpen + "seed: -1\n" + kOneVehicle, 2, "seed: expected a whole number in [0, 9223372036854775807]"},
      {kOpen + kOneVehicle + "---\nseed: 3\n", 4, "a second YAML document"},
      {kOpen + kOneVehicle + "...\n---\n", 5, "a second YAML document"},
      {kOpen + "routing: {heartbeat_s: 3, timeout_s: 2}\n" + kOneVehicle, 2,
       "routing: timeout_s 2 must exceed heartbeat_s 3"},
      {kOpen + "routing:\n  timeout_s: 3\n" + kOneVehicle, 3, "routing: timeout_s 3 must exceed heartbeat_s 3"},
      {kOpen + "routing: {max_diameter: 1}\n" + kOneVehicle, 2, "max_diameter 1 must exceed the map's diameter 6"},
      {kOpen + "routing:\n  max_diameter: 6\n" + kOneVehicle, 3, "max_diameter 6 must exceed the map's diameter 6"},
  };
  for (const BadCase& c : cases) {
    const Failure f = failure_of(c.text);
    EXPECT_EQ(f.line, c.line) << c.text << "-> " << f.what;
    EXPECT_TRUE(mentions(f, c.says)) << c.text << "-> " << f.what;
    EXPECT_TRUE(mentions(f, fmt::format("t.yaml:{}: ", c.line))) << f.what;
  }
}

// A folder given as the map, or a device as the scenario, is named for what it is
// before anything is read.
TEST(Scenario, AFolderOrADeviceIsNoFile) {
  const Failure folder = failure_of("map: .\n" + kOneVehicle);
  EXPECT_TRUE(mentions(folder, "is a folder, expected a map file")) << folder.what;
  const Failure device = failure_of([] { read_scenario("/dev/zero"); });
  EXPECT_TRUE(mentions(device, "/dev/zero: not a regular file")) << device.what;
}

TEST(Scenario, MissingMapFileIsNamed) {
  const Failure f = failure_of("map: nothere.map\n" + kOneVehicle);
  EXPECT_TRUE(mentions(f, "nothere.map")) << f.what;
  EXPECT_TRUE(mentions(f, "cannot open the map file")) << f.what;
}

}  // namespace
}  // namespace afada
