// Sizes of memory as users write them ("8G", "512M") and as afada prints them, and
// the limit a run's estimated memory is held to (the machine's memory unless the
// user sets one).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace afada {

// The machine's physical memory in bytes (sysconf), 0 if it cannot tell.
std::uint64_t physical_memory_bytes();

// "8G", "0.5G", "512M", "64K", "2T" (powers of 1000) or plain bytes, more than 0;
// nullopt for anything else.
std::optional<std::uint64_t> parse_memory_size(std::string_view text);

// "6.3 MB", "2.5 PB": one decimal, powers of 1000.
std::string memory_text(double bytes);

struct MemoryLimit {
  // The machine's memory, or no limit where it cannot tell.
  std::uint64_t bytes = physical_memory_bytes() > 0 ? physical_memory_bytes() : UINT64_MAX;
  bool given = false;  // by the user (--max-memory), else the machine's memory
  // "1.0 MB (--max-memory)", or "25.2 GB (this machine's memory; --max-memory sets another)".
  std::string describe() const;
};

}  // namespace afada
