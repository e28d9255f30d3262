#include "sim/scripted_event.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/input_error.hpp"

namespace afada {

std::string_view kind_name(ScriptedEvent::Kind k) {
  switch (k) {
    case ScriptedEvent::Kind::Add: return "add";
    case ScriptedEvent::Kind::Remove: return "remove";
    case ScriptedEvent::Kind::Crash: return "crash";
    case ScriptedEvent::Kind::Recover: return "recover";
  }
  return "?";
}

ScriptedEvent parse_scripted_event(ScriptedEvent::Kind kind, const std::string& text, const std::string& source) {
  auto fail = [&] {
    throw InputError(
        source, 0,
        fmt::format("--{} {}: expected X,Y@T (column, row, time in seconds), e.g. 3,4@120", kind_name(kind), text));
  };
  const auto comma = text.find(',');
  const auto at = text.find('@');
  if (comma == std::string::npos || at == std::string::npos || at < comma) fail();
  ScriptedEvent e{kind, {}, 0.0, 0};
  const char* b = text.data();
  auto [p1, e1] = std::from_chars(b, b + comma, e.cell.x);
  auto [p2, e2] = std::from_chars(b + comma + 1, b + at, e.cell.y);
  auto [p3, e3] = std::from_chars(b + at + 1, b + text.size(), e.t_s);
  if (e1 != std::errc() || p1 != b + comma || e2 != std::errc() || p2 != b + at || e3 != std::errc() ||
      p3 != b + text.size() || !std::isfinite(e.t_s) || e.t_s < 0.0) {
    fail();
  }
  return e;
}

std::vector<ScriptedEvent> validate_events(const GridMap& map, std::vector<ScriptedEvent> events,
                                           const std::string& source) {
  std::stable_sort(events.begin(), events.end(),
                   [](const ScriptedEvent& a, const ScriptedEvent& b) { return a.t_s < b.t_s; });
  enum class State { None, Working, Crashed };
  std::vector<State> state(map.slot_count(), State::None);
  for (std::uint32_t v = 0; v < map.slot_count(); ++v) {
    if (map.has_cell(map.position_of(CellId{v}))) state[v] = State::Working;
  }
  for (const ScriptedEvent& e : events) {
    const std::string what =
        fmt::format("{}{} {},{}@{}", e.line == 0 ? "--" : "", kind_name(e.kind), e.cell.x, e.cell.y, e.t_s);
    if (!map.inside(e.cell)) {
      throw InputError(
          source, e.line,
          fmt::format("{}: {} is outside the {}x{} map", what, to_string(e.cell), map.width(), map.height()));
    }
    State& s = state[map.id_of(e.cell).value];
    auto require = [&](bool ok, const char* expected) {
      if (!ok)
        throw InputError(source, e.line,
                         fmt::format("{}: expected {} at {} at that time", what, expected, to_string(e.cell)));
    };
    switch (e.kind) {
      case ScriptedEvent::Kind::Add:
        require(s == State::None, "no cell");
        s = State::Working;
        break;
      case ScriptedEvent::Kind::Remove:
        require(s != State::None, "a cell");
        s = State::None;
        break;
      case ScriptedEvent::Kind::Crash:
        require(s == State::Working, "a working cell");
        s = State::Crashed;
        break;
      case ScriptedEvent::Kind::Recover:
        require(s == State::Crashed, "a crashed cell");
        s = State::Working;
        break;
    }
  }
  return events;
}

}  // namespace afada
