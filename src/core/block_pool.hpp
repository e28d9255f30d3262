// Memory for many equal blocks: the routing tables' word arrays, a few per cell and
// all of one size (docs/routing.md).
//
// Blocks are carved from chunks of memory mapped for the pool. Chunks double in
// size, and from 2 MiB on the kernel is asked to back them with 2 MiB pages
// (madvise MADV_HUGEPAGE, honoured when transparent huge pages are set to
// "madvise" or "always"): a 64 x 64 floor's tables fill about 100 MB, which in
// 4 KiB pages is some 25,000 first-touch page faults and as many TLB entries. A
// freed block goes back to a free list and is handed out again; chunks are
// returned to the kernel only when the pool is destroyed, so the pool holds its
// peak.
//
// A std::pmr::memory_resource, so that a std::pmr::vector of exactly one block's
// size lives in the pool; any other size goes to the upstream resource. Safe to
// use from several threads (a mutex: blocks are taken and given back rarely,
// buffers are reused by their owners).
#pragma once

#include <cstddef>
#include <memory_resource>
#include <mutex>
#include <vector>

namespace afada {

class BlockPool : public std::pmr::memory_resource {
 public:
  // Blocks of `block_bytes` (rounded up to a cache line).
  explicit BlockPool(std::size_t block_bytes, std::pmr::memory_resource* upstream = std::pmr::new_delete_resource());
  ~BlockPool() override;
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;

  std::size_t block_bytes() const { return block_; }
  // Bytes of chunks taken from the kernel so far (address space; pages are
  // backed when first touched).
  std::size_t reserved_bytes() const;
  // Whether the kernel accepted the huge-page advice for a chunk (false without
  // transparent huge pages in the kernel, or while every chunk is smaller than a
  // huge page).
  bool huge_pages_advised() const;

 private:
  struct FreeBlock {
    FreeBlock* next;
  };
  struct Chunk {
    void* base;
    std::size_t bytes;
  };
  void* do_allocate(std::size_t bytes, std::size_t alignment) override;
  void do_deallocate(void* p, std::size_t bytes, std::size_t alignment) override;
  bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override { return this == &other; }
  bool is_block(std::size_t bytes, std::size_t alignment) const { return bytes == requested_ && alignment <= kLine; }
  void add_chunk();

  static constexpr std::size_t kLine = 64;
  std::size_t requested_;  // the size asked for (what deallocate is told)
  std::size_t block_;      // the size carved
  std::pmr::memory_resource* upstream_;
  mutable std::mutex mutex_;
  FreeBlock* free_ = nullptr;
  char* bump_ = nullptr;  // the unused rest of the newest chunk
  char* end_ = nullptr;
  std::vector<Chunk> chunks_;
  bool advised_ = false;
};

}  // namespace afada
