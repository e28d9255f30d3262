#include "cells/cell.hpp"

namespace afada {

Cell::Cell(const CellConfig& config, CellEnvironment& env, TableWorkspace& workspace)
    : env_(env),
      config_(config),
      routing_(config_, env, workspace),
      booking_(config_, env, routing_),
      reservation_(config_, env, routing_, booking_) {}

void Cell::on_timer(TimerKind kind) {
  switch (kind) {
    case TimerKind::RoutingRound:
      routing_.round();
      routing_.recompute_bay_dist(vacant_bay());
      env_.set_timer(id(), env_.now() + config_.routing_period, TimerKind::RoutingRound);
      break;
    case TimerKind::Heartbeat:
      routing_.heartbeat_round();
      env_.set_timer(id(), env_.now() + config_.heartbeat_period, TimerKind::Heartbeat);
      break;
    case TimerKind::HeartbeatTimeout: routing_.timeout_check(); break;
    case TimerKind::Reservation: reservation_.on_timer(); break;
  }
}

void Cell::on_message(Direction from, const CellMessage& message) {
  routing_.hear(from, message);
  if (const auto* q = std::get_if<ReserveRequest>(&message)) {
    reservation_.on_reserve_request(from, *q);
  } else if (const auto* a = std::get_if<ReserveReply>(&message)) {
    reservation_.on_reserve_reply(from, *a);
  } else if (const auto* l = std::get_if<ReleaseMessage>(&message)) {
    reservation_.on_release(*l);
  } else if (const auto* b = std::get_if<BookRequest>(&message)) {
    booking_.on_book_request(from, *b, reservation_.reserved_for().has_value());
  } else if (const auto* k = std::get_if<BookReply>(&message)) {
    booking_.on_book_reply(*k);
  } else if (const auto* f = std::get_if<BayFreed>(&message)) {
    booking_.on_bay_freed(*f);
  }
}

void Cell::recover(RecoveryState what, Rng& rng) {
  reservation_.forget_promises();
  routing_.recover(what, rng);
}

}  // namespace afada
