#include "parking/lot_generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "core/input_error.hpp"
#include "parking/lot_layouts.hpp"

namespace afada::parking {

using detail::blocks_of;
using detail::fail;
using detail::height_of;
using detail::is_comb;
using detail::kMaxSide;
using detail::width_of;

namespace {

std::string count_of(int n, const char* one, const char* many) { return fmt::format("{} {}", n, n == 1 ? one : many); }

bool single(const LotDef& d) { return d.access == LotAccess::Single; }

// The least aisle count of a layout, and why.
int min_aisles(const LotDef& d) { return is_comb(d) || (d.layout == LotLayout::TwoWay && single(d)) ? 1 : 2; }

const char* min_aisles_reason(const LotDef& d) {
  switch (d.layout) {
    case LotLayout::Mixed: return "a one-way circulation needs two";
    case LotLayout::TwoWay: return "an entry below one and an exit below another";
    default: return "a lot needs one";
  }
}

// The options that only some layouts or access modes take.
void check_combination(const LotDef& d) {
  if (d.layout == LotLayout::OneWay && single(d)) {
    fail(
        "--access single: the one-way lot has no two-way cell to be both entry and exit (use --layout two-way, "
        "mixed or comb)");
  }
  if (d.road_bays && !is_comb(d)) fail("--road-bays: only the comb lot has a road (--layout comb)");
  if (single(d)) {
    if (d.entries != 1)
      fail(fmt::format("--entries {}: with --access single the lot has one entry, which is also its exit", d.entries));
    if (d.exits != 1)
      fail(fmt::format("--exits {}: with --access single the lot has one exit, which is also its entry", d.exits));
  } else if (is_comb(d)) {
    if (d.entries != 1)
      fail(fmt::format("--entries {}: the comb lot has one entry, at the west end of its road", d.entries));
    if (d.exits != 1) fail(fmt::format("--exits {}: the comb lot has one exit, at the east end of its road", d.exits));
  }
}

void check_aisles_and_ports(const LotDef& d) {
  if (d.layout == LotLayout::OneWay) {
    if (d.aisles < 2 || d.aisles % 2 != 0) {
      fail(fmt::format("--aisles {}: expected an even number of aisles, at least 2 (they go up and down in pairs)",
                       d.aisles));
    }
  } else if (d.aisles < min_aisles(d)) {
    fail(fmt::format("--aisles {}: expected at least {} ({})", d.aisles, min_aisles(d), min_aisles_reason(d)));
  }
  if (d.bays_per_side < 1) fail(fmt::format("--bays-per-side {}: expected at least 1", d.bays_per_side));
  if (is_comb(d)) return;
  if (d.block < 1) fail(fmt::format("--block {}: expected at least 1", d.block));
  if (single(d)) return;
  if (d.layout == LotLayout::OneWay) {
    const int pairs = d.aisles / 2;
    if (d.entries < 1 || d.entries > pairs) {
      fail(fmt::format("--entries {}: expected 1 to {} (one per up aisle of {} aisles)", d.entries, pairs, d.aisles));
    }
    if (d.exits < 1 || d.exits > pairs) {
      fail(fmt::format("--exits {}: expected 1 to {} (one per down aisle of {} aisles)", d.exits, pairs, d.aisles));
    }
    return;
  }
  const int odd = (d.aisles + 1) / 2;
  if (d.entries < 1 || d.entries > odd) {
    fail(fmt::format("--entries {}: expected 1 to {} (one below the 1st, 3rd, ... of {} aisles)", d.entries, odd,
                     d.aisles));
  }
  if (d.exits < 1 || d.exits > d.aisles / 2) {
    fail(fmt::format("--exits {}: expected 1 to {} (one below the 2nd, 4th, ... of {} aisles)", d.exits, d.aisles / 2,
                     d.aisles));
  }
}

// The least value in [lo, hi] (stepping by `stride`) whose lot has `bays` bays, if any.
template <typename MakeDef>
std::optional<LotDef> least_reaching(int bays, int lo, int hi, int stride, MakeDef make) {
  for (int v = lo; v <= hi; v += stride) {
    const LotDef d = make(v);
    if (lot_size(d).bays >= bays) return d;
  }
  return std::nullopt;
}

// The given values with the least free ones.
LotDef least_lot(const LotRequest& r) {
  if (r.block && r.layout == LotLayout::Comb) {
    fail(fmt::format("--block {}: the comb lot has no cross-aisles (its aisles are dead ends)", *r.block));
  }
  LotDef d;
  d.layout = r.layout;
  d.access = r.access;
  d.road_bays = r.road_bays;
  d.block = r.block.value_or(d.block);
  d.entries = r.entries;
  d.exits = r.exits;
  d.bays_per_side = r.bays_per_side.value_or(1);
  if (r.aisles) {
    d.aisles = *r.aisles;
  } else if (d.layout == LotLayout::OneWay) {
    d.aisles = std::max(2, 2 * std::max(r.entries, r.exits));
  } else if (is_comb(d) || single(d)) {
    d.aisles = min_aisles(d);
  } else {
    // Entries below the odd-numbered aisles, exits below the even-numbered ones.
    d.aisles = std::max({2, 2 * r.entries - 1, 2 * r.exits});
  }
  return d;
}

}  // namespace

const char* to_string(LotLayout layout) {
  switch (layout) {
    case LotLayout::OneWay: return "one-way";
    case LotLayout::TwoWay: return "two-way";
    case LotLayout::Mixed: return "mixed";
    case LotLayout::Comb: return "comb";
  }
  return "?";
}

const char* to_string(LotAccess access) { return access == LotAccess::Single ? "single" : "separate"; }

LotLayout parse_lot_layout(const std::string& text) {
  for (LotLayout l : {LotLayout::OneWay, LotLayout::TwoWay, LotLayout::Mixed, LotLayout::Comb}) {
    if (text == to_string(l)) return l;
  }
  fail(fmt::format("--layout {}: expected one-way, two-way, mixed or comb", text));
}

LotAccess parse_lot_access(const std::string& text) {
  for (LotAccess a : {LotAccess::Separate, LotAccess::Single}) {
    if (text == to_string(a)) return a;
  }
  fail(fmt::format("--access {}: expected separate or single", text));
}

void check_lot_def(const LotDef& d) {
  check_combination(d);
  check_aisles_and_ports(d);
  if (d.aisles > kMaxSide / 3 || d.bays_per_side > kMaxSide) {
    fail(fmt::format("--aisles {} --bays-per-side {}: the grid would exceed {} columns or rows", d.aisles,
                     d.bays_per_side, kMaxSide));
  }
  if (height_of(d) > kMaxSide) {
    fail(is_comb(d) ? fmt::format("--bays-per-side {}: {} rows, more than the {} a map may have", d.bays_per_side,
                                  height_of(d), kMaxSide)
                    : fmt::format("--bays-per-side {} --block {}: {} rows, more than the {} a map may have",
                                  d.bays_per_side, d.block, height_of(d), kMaxSide));
  }
}

LotSize lot_size(const LotDef& d) {
  LotSize s;
  s.width = width_of(d);
  s.height = height_of(d);
  s.blocks = blocks_of(d);
  const int beside_aisles = 2 * d.aisles * d.bays_per_side;
  if (is_comb(d)) {
    // Beside the aisles, and beyond the road where it has no entry or exit.
    const int road_bays = d.road_bays ? s.width - (single(d) ? 1 : 2) : 0;
    s.cells = s.width * d.bays_per_side + s.width + road_bays;
    s.bays = beside_aisles + road_bays;
    return s;
  }
  // Beside the aisles, at both ends of every cross-aisle, along the top edge, and
  // along the bottom edge between the entries and exits.
  const int ports = single(d) ? 1 : d.entries + d.exits;
  s.cells = s.width * s.height - 4;
  s.bays = beside_aisles + 2 * (s.blocks + 1) + (s.width - 2) + (s.width - 2 - ports);
  return s;
}

LotDef choose_layout(const LotRequest& r) {
  if (r.bays && *r.bays < 1) fail(fmt::format("--bays {}: expected at least 1", *r.bays));
  if (!r.bays && !(r.aisles && r.bays_per_side)) {
    fail("give the lot's size: --bays N, or --aisles K and --bays-per-side M");
  }
  const LotDef base = least_lot(r);
  check_lot_def(base);
  const int want = r.bays.value_or(0);
  const int stride = base.layout == LotLayout::OneWay ? 2 : 1;
  const auto with = [&](int aisles, int per_side) {
    LotDef d = base;
    d.aisles = aisles;
    d.bays_per_side = per_side;
    return d;
  };
  std::optional<LotDef> best;
  if (r.aisles && r.bays_per_side) {
    best = base;
  } else if (r.aisles) {
    best = least_reaching(want, 1, kMaxSide, 1, [&](int m) { return with(base.aisles, m); });
  } else if (r.bays_per_side) {
    best = least_reaching(want, base.aisles, kMaxSide / 3, stride, [&](int k) { return with(k, base.bays_per_side); });
  } else {
    // Every bays-per-side with its least aisle count; keep the most square lot.
    const auto longer_side = [](const LotDef& d) { return std::max(width_of(d), height_of(d)); };
    for (int m = 1; m <= kMaxSide; ++m) {
      if (best && height_of(with(base.aisles, m)) > longer_side(*best)) break;  // only taller from here
      auto d = least_reaching(want, base.aisles, kMaxSide / 3, stride, [&](int k) { return with(k, m); });
      if (!d || height_of(*d) > kMaxSide) continue;
      if (!best || longer_side(*d) < longer_side(*best) ||
          (longer_side(*d) == longer_side(*best) && lot_size(*d).cells < lot_size(*best).cells)) {
        best = d;
      }
    }
  }
  if (!best || lot_size(*best).bays < want) {
    fail(fmt::format("--bays {}: {}", want,
                     best ? fmt::format("--aisles {} --bays-per-side {} give only {} bays", best->aisles,
                                        best->bays_per_side, lot_size(*best).bays)
                          : fmt::format("no lot of at most {} rows and columns has that many", kMaxSide)));
  }
  check_lot_def(*best);
  return *best;
}

std::string lot_options(const LotDef& d) {
  std::string out;
  if (d.layout != LotLayout::OneWay) out += fmt::format("--layout {} ", to_string(d.layout));
  if (single(d)) out += "--access single ";
  out += fmt::format("--aisles {} --bays-per-side {}", d.aisles, d.bays_per_side);
  if (!is_comb(d)) out += fmt::format(" --block {}", d.block);
  if (!is_comb(d) && !single(d)) out += fmt::format(" --entries {} --exits {}", d.entries, d.exits);
  if (d.road_bays) out += " --road-bays";
  return out;
}

std::string lot_summary(const LotDef& d) {
  const std::string ports =
      single(d) ? std::string("1 cell that is entry and exit")
                : fmt::format("{}, {}", count_of(d.entries, "entry", "entries"), count_of(d.exits, "exit", "exits"));
  const std::string per_side = count_of(d.bays_per_side, "bay", "bays");
  if (is_comb(d)) {
    return fmt::format(
        "{} off a two-way road, {} per side{}, {}",
        count_of(d.aisles, "two-way dead-end aisle", "two-way dead-end aisles"), per_side,
        d.road_bays ? ", bays along the road" : "",
        single(d) ? ports + ", at the road's west end" : "entry at the road's west end, exit at its east end");
  }
  const std::string aisles = d.layout == LotLayout::OneWay  ? count_of(d.aisles, "one-way aisle", "one-way aisles")
                             : d.layout == LotLayout::Mixed ? count_of(d.aisles, "two-way aisle", "two-way aisles") +
                                                                  " between one-way cross-aisles"
                                                            : count_of(d.aisles, "two-way aisle", "two-way aisles");
  return fmt::format("{}, {} per side in {} of at most {}, {}", aisles, per_side,
                     count_of(blocks_of(d), "block", "blocks"), d.block, ports);
}

std::string lot_map_text(const LotDef& def) {
  check_lot_def(def);
  return is_comb(def) ? detail::draw_comb_lot(def) : detail::draw_aisle_lot(def);
}

GridMap generate_lot(const LotDef& def) {
  return GridMap::parse(lot_map_text(def), fmt::format("lot-{}x{}", width_of(def), height_of(def)));
}

}  // namespace afada::parking
