// What cells say to each other (routing tables, heartbeats, the reservation and
// booking messages of cells/reservation.hpp), and the wire size of every message a
// cell or a vehicle sends, for byte counts.
#pragma once

#include <cstdint>
#include <variant>

#include "cells/reservation.hpp"
#include "cells/routing_table.hpp"
#include "core/channel.hpp"

namespace afada {

struct HeartbeatMessage {};
struct RoutingMessage {
  SnapshotPtr table;  // dist_j at the time of the broadcast
  // The sender's distance to the nearest vacant parking bay (>= D: none known): a
  // second, one-key distance vector over the same rounds (parking search).
  std::uint16_t bay_dist = 0xFFFF;
};
using CellMessage = std::variant<HeartbeatMessage, RoutingMessage, ReserveRequest, ReserveReply, ReleaseMessage,
                                 BookRequest, BookReply, BayFreed>;
MessageKind message_kind(const CellMessage& m);

// Wire size of a message, for byte counts: an 8-byte header (kind, sender id,
// length), then 6 bytes per routing entry (4-byte id, 2-byte distance), or the
// reservation fields at their natural widths.
std::size_t wire_bytes(const CellMessage& m);
std::size_t wire_bytes(const VehicleAsk& m);
std::size_t wire_bytes(const Instruction& m);

}  // namespace afada
