#include "cells/cell_messages.hpp"

namespace afada {

namespace {
constexpr std::size_t kHeaderBytes = 8;
constexpr std::size_t kEntryBytes = 6;
}  // namespace

MessageKind message_kind(const CellMessage& m) {
  switch (m.index()) {
    case 0: return MessageKind::Heartbeat;
    case 1: return MessageKind::RoutingTable;
    case 2: return MessageKind::ReserveRequest;
    case 3: return MessageKind::ReserveReply;
    case 4: return MessageKind::Release;
    case 5: return MessageKind::BookRequest;
    case 6: return MessageKind::BookReply;
    default: return MessageKind::BayFreed;
  }
}

namespace {
// The inheritance rule's fields: a rank (level, since, id) and a count and list of
// searched cells; a reply's refusal reason only when it is not a plain one.
constexpr std::size_t kRankBytes = 1 + 8 + 4;
std::size_t searched_bytes(const std::vector<CellId>& s) { return 2 + 4 * s.size(); }
}  // namespace

std::size_t wire_bytes(const CellMessage& m) {
  if (const auto* r = std::get_if<RoutingMessage>(&m)) return kHeaderBytes + kEntryBytes * r->table->present;
  if (const auto* q = std::get_if<ReserveRequest>(&m)) {
    const std::size_t base = kHeaderBytes + 4 + 4 + 4 + 1 + 1 + 4;  // vehicle, seq, goal, depth, horizon, budget
    return q->priority ? base + kRankBytes + searched_bytes(q->searched) : base;
  }
  if (const auto* a = std::get_if<ReserveReply>(&m)) {
    const std::size_t base = kHeaderBytes + 4 + 4 + 1 + 4 + 1;  // ..., blocker, parked
    const bool reason = a->refusal != ReserveReply::Refusal::Busy || !a->searched.empty();
    const std::size_t onward = a->onward.empty() ? 0 : 1 + a->onward.size();  // a count, a port each
    return (reason ? base + 1 + searched_bytes(a->searched) : base) + onward;
  }
  if (const auto* b = std::get_if<BookRequest>(&m)) return kHeaderBytes + 4 + 4 + 1 + b->back.size();
  if (const auto* b = std::get_if<BookReply>(&m)) return kHeaderBytes + 4 + 4 + 4 + 1 + b->back.size();
  if (std::holds_alternative<BayFreed>(m)) return kHeaderBytes + 4 + 2;
  switch (message_kind(m)) {
    case MessageKind::Release: return kHeaderBytes + 4;
    default: return kHeaderBytes;
  }
}

std::size_t wire_bytes(const VehicleAsk& m) {
  return kHeaderBytes + 4 + 4 + 4 * m.goals.size() + 4 + 1 + (m.priority ? kRankBytes : 0) + (m.bay ? 4 : 0);
}
std::size_t wire_bytes(const Instruction& m) {
  const std::size_t onward = m.onward.empty() ? 0 : 1 + m.onward.size();
  return kHeaderBytes + 1 + 4 + 1 + 4 + 1 + 4 + 1 + (m.bay ? 4 : 0) + onward;
}

}  // namespace afada
