#include "sim/routing_report.hpp"

#include <fmt/format.h>

namespace afada {

nlohmann::ordered_json counts_json(const MessageCounts& c) {
  return {{"sent", c.sent},
          {"delivered", c.delivered},
          {"lost", c.lost},
          {"duplicated", c.duplicated},
          {"undeliverable", c.undeliverable},
          {"bytes", c.bytes_sent}};
}

std::string recovery_name(RecoveryState r) {
  switch (r) {
    case RecoveryState::Keep: return "keep";
    case RecoveryState::Empty: return "empty";
    case RecoveryState::Corrupt: return "corrupt";
  }
  return "?";
}

nlohmann::ordered_json routing_report(const RoutingRun& run, const RoutingReportInfo& info) {
  using nlohmann::ordered_json;
  const GridMap& map = run.map();
  const MapStats& stats = run.map_stats();
  const auto& p = run.config().network;
  const auto& net = run.network();
  ordered_json j;
  j["command"] = "routing";
  j["map"] = {{"file", info.map_file},
              {"name", map.name()},
              {"width", map.width()},
              {"height", map.height()},
              {"format", map.format() == GridMap::Format::Afada ? "afada" : "movingai"}};
  j["cells"] = stats.cells;
  j["links"] = stats.links;
  j["moves"] = stats.moves;
  // Restricted tables never need the map's diameter (a BFS from every cell).
  j["diameter"] = net.restricted() ? ordered_json(nullptr) : ordered_json(stats.diameter);
  if (net.restricted()) {
    ordered_json d = ordered_json::array();
    for (const std::uint32_t k : net.route_keys()) {
      const Position c = map.position_of(CellId{k});
      d.push_back(ordered_json::array({c.x, c.y}));
    }
    j["destinations"] = {{"count", net.route_keys().size()}, {"cells", d}};
  }
  j["seed"] = p.seed;
  j["parameters"] = {
      {"max_diameter", net.max_diameter()},
      {"max_diameter_source", !info.max_diameter_defaulted ? "--max-diameter"
                              : net.restricted()         ? "default: 2 * (longest route to a destination) + 2"
                                                         : "default: 2 * diameter + 2"},
      {"routing_period_s", p.routing_period_s},
      {"heartbeat_period_s", p.heartbeat_period_s},
      {"heartbeat_timeout_s", p.heartbeat_timeout_s},
      {"latency_s", p.channel.latency_s},
      {"latency_jitter_s", p.channel.latency_jitter_s},
      {"loss", p.channel.loss},
      {"duplication", p.channel.duplication},
      {"corrupt", p.corrupt_start},
      {"recovery_state", recovery_name(p.recovery)},
      {"until_s", run.config().until_s ? ordered_json(*run.config().until_s) : ordered_json("auto")},
  };
  ordered_json events = ordered_json::array();
  for (const EventOutcome& o : run.outcomes()) {
    ordered_json e;
    e["kind"] = o.kind;
    e["cell"] = o.cell ? ordered_json::array({o.cell->x, o.cell->y}) : ordered_json(nullptr);
    e["t_s"] = o.t_s;
    e["live_cells"] = o.live_cells;
    e["live_diameter"] = o.live_diameter;
    e["converged_after_s"] = o.converged_after_s ? ordered_json(*o.converged_after_s) : ordered_json(nullptr);
    e["rounds_to_converge"] =
        o.converged_after_s ? ordered_json(*o.converged_after_s / p.routing_period_s) : ordered_json(nullptr);
    e["first_converged_after_s"] =
        o.first_converged_after_s ? ordered_json(*o.first_converged_after_s) : ordered_json(nullptr);
    e["relapses"] = o.relapses;
    e["wrong_after_first_s"] = o.wrong_after_first_s;
    events.push_back(e);
  }
  j["events"] = events;
  ordered_json msgs;
  for (MessageKind kind : {MessageKind::Heartbeat, MessageKind::RoutingTable}) {  // the kinds of a routing run
    msgs[std::string(message_kind_name(kind))] = counts_json(net.channel().counts(kind));
  }
  msgs["total"] = counts_json(net.channel().total());
  j["messages"] = msgs;
  j["end_time_s"] = run.end_time_s();
  j["final"] = {{"live_cells", run.tracker().checker().live_cells().size()},
                {"tables_correct", run.tracker().converged()},
                {"wrong_cells", run.tracker().wrong_cells()},
                {"table_changes", net.table_changes()},
                {"simulator_events", run.events_executed()}};
  j["wall_clock"] = {{"note", "not deterministic; excluded from comparisons"},
                     {"seconds", info.wall_seconds},
                     {"threads", p.routing_threads},
                     {"recomputes_beside", net.recomputes_beside()},
                     {"recomputes_here", net.recomputes_here()}};
  return j;
}

std::string routing_tables_csv(const CellNetwork& network) {
  const GridMap& map = network.map();
  std::string out = "cell_x,cell_y,dest_x,dest_y,dist,next_x,next_y\n";
  for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
    const CellId id{v};
    if (!network.is_live(id)) continue;
    const RoutingTable& t = network.cell(id)->routing();
    const Position c = map.position_of(id);
    for (const std::uint32_t k : network.route_keys()) {
      const std::uint16_t d = t.dist(CellId{k});
      if (d == kNoRoute) continue;
      const Position dest = map.position_of(CellId{k});
      const std::uint8_t nx = t.next(CellId{k});
      const Position hop = nx < kPortCount ? step(c, static_cast<Direction>(nx)) : c;
      fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{}\n", c.x, c.y, dest.x, dest.y, d, hop.x, hop.y);
    }
  }
  return out;
}

std::string routing_summary(const RoutingRun& run, const RoutingReportInfo& info) {
  const MapStats& stats = run.map_stats();
  const auto& p = run.config().network;
  const auto& net = run.network();
  const std::string shape =
      net.restricted() ? fmt::format("routes to {} destinations only", net.route_keys().size())
                       : fmt::format("diameter {}", stats.diameter);
  std::string s = fmt::format("afada routing {}: {} cells, {} links, {} moves, {}, D = {}{}\n", run.map().name(),
                              stats.cells, stats.links, stats.moves, shape, net.max_diameter(),
                              info.max_diameter_defaulted ? " (default)" : "");
  s += fmt::format(
      "  seed {}, round every {} s, heartbeat {} s / timeout {} s, latency {} s (+{} jitter), loss {}, "
      "duplication {}{}\n",
      p.seed, p.routing_period_s, p.heartbeat_period_s, p.heartbeat_timeout_s, p.channel.latency_s,
      p.channel.latency_jitter_s, p.channel.loss, p.channel.duplication, p.corrupt_start ? ", corrupted start" : "");
  for (const EventOutcome& o : run.outcomes()) {
    const std::string what = o.cell ? fmt::format("{} {}", o.kind, to_string(*o.cell)) : o.kind;
    std::string result = "not converged";
    if (o.converged_after_s) {
      const double rounds = *o.converged_after_s / p.routing_period_s;
      result = fmt::format("converged after {:.1f} s = {:.1f} rounds", *o.converged_after_s, rounds);
      if (o.kind == "start" && o.live_diameter > 0) {
        result += fmt::format(" ({:.2f} rounds per hop of {})", rounds / o.live_diameter,
                              net.restricted() ? "the longest route" : "diameter");
      }
    }
    if (o.relapses > 0) {
      result += fmt::format("; first correct after {:.1f} s, then wrong again {} times for {:.1f} s in all",
                            *o.first_converged_after_s, o.relapses, o.wrong_after_first_s);
    }
    s += fmt::format("  t = {:>8.1f} s  {:<18} {:>5} live cells  {}\n", o.t_s, what, o.live_cells, result);
  }
  const MessageCounts total = net.channel().total();
  s += fmt::format(
      "  end t = {:.1f} s: tables {} ({} of {} live cells wrong); {} messages, {:.1f} MB on the wire; wall {:.2f} s\n",
      run.end_time_s(), run.tracker().converged() ? "correct" : "NOT correct", run.tracker().wrong_cells(),
      run.tracker().checker().live_cells().size(), total.sent, static_cast<double>(total.bytes_sent) / 1e6,
      info.wall_seconds);
  return s;
}

}  // namespace afada
