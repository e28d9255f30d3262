#include "core/block_pool.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
// AddressSanitizer does not see into the pool: it is told which blocks are out, so
// that a freed block's use is reported as it would be for operator new's.
#define AFADA_POOL_POISON(p, n) ASAN_POISON_MEMORY_REGION((p), (n))
#define AFADA_POOL_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION((p), (n))
#else
#define AFADA_POOL_POISON(p, n) ((void)(p), (void)(n))
#define AFADA_POOL_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

namespace afada {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20U;  // x86-64's PMD page
constexpr std::size_t kSmallPage = 4096;
constexpr std::size_t kBlocksPerChunkAtLeast = 64;

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }
}  // namespace

BlockPool::BlockPool(std::size_t block_bytes, std::pmr::memory_resource* upstream)
    : requested_(block_bytes), block_(round_up(block_bytes == 0 ? 1 : block_bytes, kLine)), upstream_(upstream) {}

BlockPool::~BlockPool() {
  for (const Chunk& c : chunks_) {
    AFADA_POOL_UNPOISON(c.base, c.bytes);
    munmap(c.base, c.bytes);
  }
}

std::size_t BlockPool::reserved_bytes() const {
  const std::lock_guard lock(mutex_);
  std::size_t b = 0;
  for (const Chunk& c : chunks_) b += c.bytes;
  return b;
}

bool BlockPool::huge_pages_advised() const {
  const std::lock_guard lock(mutex_);
  return advised_;
}

// Chunks double in size from room for a few blocks (a small floor's tables stay
// small) up to whole huge pages; from there on each chunk is aligned to a huge page
// and advised, so that every 2 MiB of it can be one page: more address space is
// mapped than needed and the unaligned ends are given back.
void BlockPool::add_chunk() {
  const std::size_t first = round_up(kBlocksPerChunkAtLeast * block_, kSmallPage);
  const std::size_t want = chunks_.empty() ? first : std::max(first, 2 * chunks_.back().bytes);
  const bool huge = want >= kHugePage;
  const std::size_t bytes = huge ? round_up(want, kHugePage) : want;
  const std::size_t mapped = huge ? bytes + kHugePage : bytes;
  chunks_.reserve(chunks_.size() + 1);  // nothing throws once the chunk is mapped
  void* raw = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = huge ? round_up(start, kHugePage) : start;
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t tail = aligned + bytes;
  if (start + mapped > tail) munmap(reinterpret_cast<void*>(tail), start + mapped - tail);
  auto* base = reinterpret_cast<char*>(aligned);
  // Advice only: without transparent huge pages the chunk works the same in small pages.
  if (huge) advised_ = madvise(base, bytes, MADV_HUGEPAGE) == 0 || advised_;
  AFADA_POOL_POISON(base, bytes);
  chunks_.push_back({base, bytes});
  bump_ = base;
  end_ = base + bytes;
}

void* BlockPool::do_allocate(std::size_t bytes, std::size_t alignment) {
  if (!is_block(bytes, alignment)) return upstream_->allocate(bytes, alignment);
  const std::lock_guard lock(mutex_);
  if (free_ != nullptr) {
    FreeBlock* b = free_;
    AFADA_POOL_UNPOISON(b, block_);
    free_ = b->next;
    return b;
  }
  if (static_cast<std::size_t>(end_ - bump_) < block_) add_chunk();
  void* p = bump_;
  bump_ += block_;
  AFADA_POOL_UNPOISON(p, block_);
  return p;
}

void BlockPool::do_deallocate(void* p, std::size_t bytes, std::size_t alignment) {
  if (!is_block(bytes, alignment)) {
    upstream_->deallocate(p, bytes, alignment);
    return;
  }
  const std::lock_guard lock(mutex_);
  free_ = ::new (p) FreeBlock{free_};
  AFADA_POOL_POISON(p, block_);
}

}  // namespace afada
