// The message channel between adjacent cells: latency (fixed plus uniform jitter),
// loss and duplication, drawn from one seeded stream, with counts and bytes per
// message kind. Whether the receiver is still there when a message arrives is the
// caller's business (the physical world knows, the channel does not).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string_view>

#include "core/event_queue.hpp"
#include "core/rng.hpp"

namespace afada {

struct ChannelParams {
  double latency_s = 0.005;       // fixed part of the one-way delay; a serial link is fast
  double latency_jitter_s = 0.0;  // extra delay, uniform in [0, jitter]; > 0 lets messages overtake
  double loss = 0.0;              // probability that a message is lost
  double duplication = 0.0;       // probability that a message is delivered twice
};

// Cell to cell: heartbeats and routing tables (the foundation), then the
// reservation protocol; cell to vehicle and back: the vehicle link.
enum class MessageKind : std::uint8_t {
  Heartbeat = 0,
  RoutingTable = 1,
  ReserveRequest = 2,
  ReserveReply = 3,
  Release = 4,
  VehicleAsk = 5,
  Instruction = 6,
  BookRequest = 7,
  BookReply = 8,
  BayFreed = 9,
};
inline constexpr std::size_t kMessageKindCount = 10;
std::string_view message_kind_name(MessageKind k);

struct MessageCounts {
  std::uint64_t sent = 0;           // handed to the channel
  std::uint64_t lost = 0;           // dropped by the loss model
  std::uint64_t duplicated = 0;     // extra copies made by the duplication model
  std::uint64_t delivered = 0;      // handed to a live receiver
  std::uint64_t undeliverable = 0;  // arrived at a removed or crashed cell
  std::uint64_t bytes_sent = 0;     // wire bytes of `sent` (the sender's model, e.g. wire_bytes() in cells/cell_messages.hpp)
  MessageCounts& operator+=(const MessageCounts& o);
};

// What happens to one message: how many copies arrive (0 = lost, 2 = duplicated)
// and after which delay each.
struct MessageFate {
  int copies = 1;
  std::array<SimDuration, 2> latency{};
};

class Channel {
 public:
  // `deliver` is called at arrival time and returns whether a live receiver took it.
  using Deliver = std::function<bool()>;

  // `stream` tells apart the channels of one run (each draws its own numbers).
  Channel(EventQueue& queue, const ChannelParams& params, std::uint64_t seed, std::uint64_t stream = 0);

  // Sends one message through the queue.
  void send(MessageKind kind, std::size_t wire_bytes, Deliver deliver);

  // For callers that schedule deliveries themselves (one event per broadcast):
  // decides a message's fate and counts it as sent. Every message takes the same
  // number of random draws, so later fates never depend on earlier outcomes.
  MessageFate admit(MessageKind kind, std::size_t wire_bytes);
  // Counts the arrival of one copy admitted earlier.
  void record_arrival(MessageKind kind, bool delivered);

  const ChannelParams& params() const { return params_; }
  const MessageCounts& counts(MessageKind k) const { return counts_[static_cast<std::size_t>(k)]; }
  MessageCounts total() const;

 private:
  SimDuration draw_latency();

  EventQueue& queue_;
  ChannelParams params_;
  SimDuration fixed_latency_;  // latency_s, when there is no jitter to draw
  Rng rng_;
  std::array<MessageCounts, kMessageKindCount> counts_{};
};

}  // namespace afada
