#include "core/channel.hpp"

namespace afada {

std::string_view message_kind_name(MessageKind k) {
  switch (k) {
    case MessageKind::Heartbeat: return "heartbeat";
    case MessageKind::RoutingTable: return "routing_table";
    case MessageKind::ReserveRequest: return "reserve_request";
    case MessageKind::ReserveReply: return "reserve_reply";
    case MessageKind::Release: return "release";
    case MessageKind::VehicleAsk: return "vehicle_ask";
    case MessageKind::Instruction: return "instruction";
    case MessageKind::BookRequest: return "book_request";
    case MessageKind::BookReply: return "book_reply";
    case MessageKind::BayFreed: return "bay_freed";
  }
  return "unknown";
}

Channel::Channel(EventQueue& queue, const ChannelParams& params, std::uint64_t seed, std::uint64_t stream)
    : queue_(queue),
      params_(params),
      fixed_latency_(from_seconds(params.latency_s)),
      rng_(seed, StreamPurpose::Channel, stream) {}

SimDuration Channel::draw_latency() {
  if (params_.latency_jitter_s <= 0.0) return fixed_latency_;
  return from_seconds(params_.latency_s + rng_.uniform(0.0, params_.latency_jitter_s));
}

MessageFate Channel::admit(MessageKind kind, std::size_t wire_bytes) {
  MessageCounts& c = counts_[static_cast<std::size_t>(kind)];
  ++c.sent;
  c.bytes_sent += wire_bytes;
  const bool lost = rng_.bernoulli(params_.loss);
  const bool duplicate = rng_.bernoulli(params_.duplication);
  MessageFate f;
  f.latency = {draw_latency(), draw_latency()};
  if (lost) {
    ++c.lost;
    f.copies = 0;
  } else if (duplicate) {
    ++c.duplicated;
    f.copies = 2;
  }
  return f;
}

void Channel::record_arrival(MessageKind kind, bool delivered) {
  MessageCounts& c = counts_[static_cast<std::size_t>(kind)];
  (delivered ? c.delivered : c.undeliverable) += 1;
}

void Channel::send(MessageKind kind, std::size_t wire_bytes, Deliver deliver) {
  const MessageFate f = admit(kind, wire_bytes);
  for (int i = 0; i < f.copies; ++i) {
    queue_.schedule_after(f.latency[static_cast<std::size_t>(i)],
                          [this, kind, deliver] { record_arrival(kind, deliver()); });
  }
}

MessageCounts& MessageCounts::operator+=(const MessageCounts& o) {
  sent += o.sent;
  lost += o.lost;
  duplicated += o.duplicated;
  delivered += o.delivered;
  undeliverable += o.undeliverable;
  bytes_sent += o.bytes_sent;
  return *this;
}

MessageCounts Channel::total() const {
  MessageCounts t;
  for (const MessageCounts& c : counts_) t += c;
  return t;
}

}  // namespace afada
