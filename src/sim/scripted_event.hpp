// Scripted topology changes of a run: cells added, removed, crashed and recovered
// at given simulated times, written "X,Y@T" on the command line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/grid_map.hpp"

namespace afada {

struct ScriptedEvent {
  enum class Kind { Add, Remove, Crash, Recover };
  Kind kind = Kind::Add;
  Position cell;
  double t_s = 0.0;
  int line = 0;  // where a scenario file gave it (0: the command line)
};

std::string_view kind_name(ScriptedEvent::Kind k);  // "add", "remove", ...

// Parses "X,Y@T" for an event of `kind`; throws InputError naming `source`.
ScriptedEvent parse_scripted_event(ScriptedEvent::Kind kind, const std::string& text, const std::string& source);

// Orders events by time (stable: equal times keep their given order) and checks
// that each makes sense when it happens: add where there is no cell, remove where
// there is one, crash a working cell, recover a crashed one. Throws InputError.
std::vector<ScriptedEvent> validate_events(const GridMap& map, std::vector<ScriptedEvent> events,
                                           const std::string& source);

}  // namespace afada
