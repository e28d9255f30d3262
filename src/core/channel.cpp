#include "core/channel.hpp"

namespace afada {

std::string_view message_kind_name(MessageKind k) {
  switch (k) {
    case MessageKind::Heartbeat: return "heartbeat";
    case MessageKind::RoutingTable: return "routing_table";
  }
  return "unknown";
}

Channel::Channel(EventQueue& queue, const ChannelParams& params, std::uint64_t seed)
    : queue_(queue), params_(params), rng_(seed, StreamPurpose::Channel) {}

SimDuration Channel::draw_latency() {
  double s = params_.latency_s;
  if (params_.latency_jitter_s > 0.0) s += rng_.uniform(0.0, params_.latency_jitter_s);
  return from_seconds(s);
}

void Channel::schedule_delivery(MessageKind kind, const Deliver& deliver) {
  queue_.schedule_after(draw_latency(), [this, kind, deliver] {
    MessageCounts& c = counts_[static_cast<std::size_t>(kind)];
    (deliver() ? c.delivered : c.undeliverable) += 1;
  });
}

void Channel::send(MessageKind kind, std::size_t wire_bytes, Deliver deliver) {
  MessageCounts& c = counts_[static_cast<std::size_t>(kind)];
  ++c.sent;
  c.bytes_sent += wire_bytes;
  // Draw loss and duplication for every message, so the stream's use does not
  // depend on earlier outcomes beyond the message count.
  const bool lost = rng_.bernoulli(params_.loss);
  const bool duplicate = rng_.bernoulli(params_.duplication);
  if (lost) {
    ++c.lost;
    return;
  }
  if (duplicate) {
    ++c.duplicated;
    schedule_delivery(kind, deliver);
  }
  schedule_delivery(kind, std::move(deliver));
}

MessageCounts Channel::total() const {
  MessageCounts t;
  for (const MessageCounts& c : counts_) {
    t.sent += c.sent;
    t.lost += c.lost;
    t.duplicated += c.duplicated;
    t.delivered += c.delivered;
    t.undeliverable += c.undeliverable;
    t.bytes_sent += c.bytes_sent;
  }
  return t;
}

}  // namespace afada
