// Lifelong multi-robot runs (scen: {..., lifelong: true}): every agent is given a
// new random goal each time it reaches one, until duration_s. The goals are
// reassigned and counted, a seed gives byte-identical outputs, nothing collides
// (by the safety monitor and by the timeline rebuilt from the moves alone), a new
// goal ranks as a new task, and bad keys are refused with their line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/input_error.hpp"
#include "sim/traffic_report.hpp"
#include "sim/traffic_run.hpp"
#include "timeline.hpp"

namespace afada {
namespace {

const std::string kNetworks = AFADA_SOURCE_DIR "/networks";

Scenario scenario_from(const std::string& yaml) { return parse_scenario(yaml, "l.yaml", kNetworks); }

// `agents` agents of random-32-32-10's first tasks, the inheritance rule, grid.
std::string lifelong_yaml(int agents, double duration_s, std::uint64_t seed, bool lifelong = true) {
  return "map: random-32-32-10.map\n"
         "backend: grid\n"
         "seed: " +
         std::to_string(seed) + "\nduration_s: " + std::to_string(duration_s) +
         "\nprotocol: {reservation: single, tie_break: inherit}\n"
         "scen: {file: random-32-32-10-random-1.scen, agents: " +
         std::to_string(agents) + (lifelong ? ", lifelong: true" : "") + "}\n";
}

struct Failure {
  int line = -1;
  std::string what = "no error";
};

Failure failure_of(const std::string& yaml) {
  try {
    scenario_from(yaml);
  } catch (const InputError& e) {
    return {e.line(), e.what()};
  }
  return {};
}

TEST(Lifelong, ScenKeyMakesEveryAgentLifelong) {
  const Scenario s = scenario_from(lifelong_yaml(5, 60, 1));
  ASSERT_EQ(s.vehicles.size(), 5U);
  for (const VehicleSpec& v : s.vehicles) {
    EXPECT_TRUE(v.lifelong) << v.name;
    EXPECT_EQ(v.destinations.size(), 1U) << "the first goal is the .scen file's";
  }
  for (const VehicleSpec& v : scenario_from(lifelong_yaml(5, 60, 1, false)).vehicles) EXPECT_FALSE(v.lifelong);
  // A listed vehicle may be lifelong too.
  const Scenario listed =
      scenario_from("map: open-8x8.map\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3]], lifelong: true}\n");
  EXPECT_TRUE(listed.vehicles.at(0).lifelong);
}

TEST(Lifelong, BadKeysAreRefusedWithTheirLine) {
  const std::string map = "map: random-32-32-10.map\n";
  struct Case {
    std::string yaml;
    int line;
    std::string part;
  };
  const std::vector<Case> cases{
      {map + "scen: {file: random-32-32-10-random-1.scen, agents: 3, lifelong: maybe}\n", 2,
       "lifelong: expected true or false"},
      {map + "scen: {file: random-32-32-10-random-1.scen, agents: 3, life_long: true}\n", 2,
       "scen: unknown key 'life_long' (expected one of: file, agents, lifelong)"},
      {map + "scen: {file: random-32-32-10-random-1.scen, agents: -1, lifelong: true}\n", 2,
       "agents: expected a whole number in [0, 100000]"},
      {"map: open-8x8.map\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3]], lifelong: 2}\n", 3,
       "lifelong: expected true or false"},
      {"map: open-8x8.map\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3]], lifelong: true, leave: true}\n", 3,
       "vehicle v0: lifelong does not go with leave: true"},
      {"map: open-8x8.map\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3], [4, 4]], order: one, lifelong: "
       "true}\n",
       3, "vehicle v0: lifelong does not go with order: one"},
      {"map: open-8x8.map\ncontroller: self_nav\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3]], lifelong: "
       "true}\n",
       4, "vehicle v0: lifelong does not go with controller self_nav"},
      {"map: open-8x8.map\nrouting: {destinations: used}\nvehicles:\n  - {start: [0, 0], destinations: [[3, 3]], "
       "lifelong: true}\n",
       2, "destinations: used does not go with lifelong vehicles"},
  };
  for (const Case& c : cases) {
    const Failure f = failure_of(c.yaml);
    EXPECT_EQ(f.line, c.line) << c.yaml << f.what;
    EXPECT_NE(f.what.find(c.part), std::string::npos) << c.yaml << f.what;
  }
}

// Two lifelong vehicles may share a goal: neither stays there, so the one-shot
// check that no two vehicles end on one cell does not apply.
TEST(Lifelong, SharedGoalsAreAllowed) {
  EXPECT_NO_THROW(
      scenario_from("map: open-8x8.map\nvehicles:\n"
                    "  - {start: [0, 0], destinations: [[3, 3]], lifelong: true}\n"
                    "  - {start: [7, 7], destinations: [[3, 3]], lifelong: true}\n"));
}

TEST(Lifelong, GoalsAreReassignedCountedAndSafe) {
  TrafficRun run(scenario_from(lifelong_yaml(30, 150, 2)));
  run.run();
  EXPECT_DOUBLE_EQ(run.end_s(), 150.0) << "a lifelong run lasts its whole duration";
  EXPECT_FALSE(run.all_done());
  EXPECT_EQ(run.safety().collisions(), 0U);
  EXPECT_EQ(run.safety().illegal_moves(), 0U);
  std::vector<MoveRecord> rows = run.moves();
  for (const MoveRecord& m : run.unfinished_moves()) rows.push_back(m);
  EXPECT_EQ(testing::overlaps_from_moves(rows), 0U);

  std::uint64_t goals = 0;
  std::size_t several = 0;
  for (const VehicleOutcome& o : run.outcomes()) {
    goals += o.goals;
    several += o.goals >= 2 ? 1 : 0;
    EXPECT_FALSE(o.done) << o.name;
    EXPECT_EQ(o.destinations_left, 1U) << o.name << ": always one goal ahead";
  }
  // 30 agents on a 32x32 map for 150 moves' time: most reach their first goal
  // (the .scen's) and at least one drawn after it.
  EXPECT_GE(several, 20U);
  const nlohmann::ordered_json m = traffic_metrics(run, {});
  ASSERT_TRUE(m.contains("lifelong"));
  const auto& l = m["lifelong"];
  EXPECT_EQ(l["agents"], 30);
  EXPECT_EQ(l["goals_reached"].get<std::uint64_t>(), goals);
  EXPECT_DOUBLE_EQ(l["goals_per_s"].get<double>(), static_cast<double>(goals) / 150.0);
  EXPECT_DOUBLE_EQ(l["goals_per_s_per_agent"].get<double>(), static_cast<double>(goals) / 150.0 / 30.0);
  EXPECT_EQ(l["moves"].get<std::uint64_t>(), m["sum_of_steps"].get<std::uint64_t>());
  EXPECT_GT(l["messages_per_move"].get<double>(), 2.0) << "at least an ask, a request, a reply and an instruction";
  for (const auto& v : m["vehicles"]) EXPECT_TRUE(v.contains("goals"));
}

// Goals are drawn only where the vehicle can go: on a map of two rooms with no way
// between them, each vehicle keeps reaching goals in its own room (a goal in the
// other would leave it waiting for good).
TEST(Lifelong, GoalsStayInTheVehiclesOwnPartOfTheMap) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "afada-test-lifelong";
  std::filesystem::create_directories(dir);
  {
    std::ofstream map(dir / "two-rooms.map");
    map << "type octile\nheight 3\nwidth 7\nmap\n...@...\n...@...\n...@...\n";
  }
  TrafficRun run(
      parse_scenario("map: two-rooms.map\nbackend: grid\nduration_s: 120\n"
                     "protocol: {reservation: single, tie_break: inherit}\nvehicles:\n"
                     "  - {start: [0, 0], destinations: [[2, 2]], lifelong: true}\n"
                     "  - {start: [1, 1], destinations: [[0, 2]], lifelong: true}\n"
                     "  - {start: [6, 0], destinations: [[4, 2]], lifelong: true}\n",
                     "rooms.yaml", dir));
  run.run();
  for (const VehicleOutcome& o : run.outcomes()) EXPECT_GE(o.goals, 10U) << o.name;
  for (const MoveRecord& m : run.moves()) {
    ASSERT_TRUE(m.to);
    EXPECT_EQ(m.to->x < 3, m.vehicle.value < 2) << "vehicle " << m.vehicle.value << " left its room";
  }
  EXPECT_EQ(run.safety().collisions(), 0U);
  std::filesystem::remove_all(dir);
}

// A new goal is a new task: the vehicle's rank (the inheritance rule's) dates from
// the moment it reached its last goal, so it ranks below every vehicle that has
// been on its way for longer, as PIBT resets an agent's priority at its goal.
TEST(Lifelong, ANewGoalRanksAsANewTask) {
  TrafficRun run(scenario_from(lifelong_yaml(20, 100, 3)));
  run.run();
  std::size_t checked = 0;
  for (std::size_t i = 0; i < run.scenario().vehicles.size(); ++i) {
    const GuidedVehicle* v = run.guided(i);
    ASSERT_NE(v, nullptr);
    if (v->goals_reached() == 0) continue;
    ASSERT_TRUE(v->progress_at());  // when it reached its last goal
    EXPECT_EQ(v->rank().since_us, v->progress_at()->count()) << i;
    EXPECT_EQ(v->rank().level, 1) << i << ": a vehicle with a goal ahead has work left";
    ++checked;
  }
  EXPECT_GE(checked, 15U);
}

TEST(Lifelong, OneSeedGivesTheSameBytes) {
  const Scenario s = scenario_from(lifelong_yaml(25, 120, 5));
  TrafficRun a(s), b(s);
  a.run();
  b.run();
  EXPECT_EQ(moves_csv(a), moves_csv(b));
  EXPECT_EQ(traffic_metrics(a, {}).dump(), traffic_metrics(b, {}).dump());
  // Another seed draws other goals (and other phases).
  TrafficRun c(scenario_from(lifelong_yaml(25, 120, 6)));
  c.run();
  EXPECT_NE(moves_csv(a), moves_csv(c));
}

// The one-shot run is as before: agents stay at their goals, the run ends when
// all are there, and metrics.json has no lifelong figures.
TEST(Lifelong, OneShotIsUnchanged) {
  TrafficRun run(scenario_from(lifelong_yaml(10, 600, 1, false)));
  run.run();
  EXPECT_TRUE(run.all_done());
  EXPECT_LT(run.end_s(), 600.0);
  const nlohmann::ordered_json m = traffic_metrics(run, {});
  EXPECT_FALSE(m.contains("lifelong"));
  for (const auto& v : m["vehicles"]) EXPECT_FALSE(v.contains("goals"));
  // (A vehicle pushed off its goal and back reaches it again.)
  for (const VehicleOutcome& o : run.outcomes()) EXPECT_GE(o.goals, 1U) << o.name;
}

// agents: 0 is the cells alone for the whole duration: the routing-only cost the
// lifelong benchmark prints beside each run.
TEST(Lifelong, NoAgentsRunTheCellsAlone) {
  TrafficRun run(scenario_from(lifelong_yaml(0, 50, 1)));
  run.run();
  EXPECT_DOUBLE_EQ(run.end_s(), 50.0);
  EXPECT_TRUE(run.moves().empty());
  const nlohmann::ordered_json m = traffic_metrics(run, {});
  EXPECT_EQ(m["lifelong"]["agents"], 0);
  EXPECT_EQ(m["lifelong"]["goals_reached"], 0);
  EXPECT_TRUE(m["lifelong"]["goals_per_s_per_agent"].is_null());
  EXPECT_GT(m["messages"]["routing_table"]["sent"].get<std::uint64_t>(), 0U);
}

}  // namespace
}  // namespace afada
