#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include "core/block_pool.hpp"

namespace afada {
namespace {

// An upstream that counts what reaches it.
class CountingResource : public std::pmr::memory_resource {
 public:
  int allocations = 0;
  int deallocations = 0;

 private:
  void* do_allocate(std::size_t bytes, std::size_t alignment) override {
    ++allocations;
    return std::pmr::new_delete_resource()->allocate(bytes, alignment);
  }
  void do_deallocate(void* p, std::size_t bytes, std::size_t alignment) override {
    ++deallocations;
    std::pmr::new_delete_resource()->deallocate(p, bytes, alignment);
  }
  bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
};

constexpr std::size_t kHugePage = std::size_t{2} << 20U;

TEST(BlockPool, HandsOutDistinctCacheAlignedBlocksAndReusesFreedOnes) {
  CountingResource up;
  BlockPool pool(8192, &up);
  EXPECT_EQ(pool.block_bytes(), 8192U);
  void* a = pool.allocate(8192, 2);
  void* b = pool.allocate(8192, 2);
  EXPECT_NE(a, b);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0U);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) % 64, 0U);
  std::memset(a, 0xAB, 8192);  // the whole block is ours
  std::memset(b, 0xCD, 8192);
  EXPECT_EQ(static_cast<unsigned char*>(a)[8191], 0xAB);
  pool.deallocate(a, 8192, 2);
  EXPECT_EQ(pool.allocate(8192, 2), a);  // the freed block comes back first
  pool.deallocate(a, 8192, 2);
  pool.deallocate(b, 8192, 2);
  EXPECT_EQ(up.allocations, 0);
  EXPECT_EQ(pool.reserved_bytes(), 64U * 8192U);  // the first chunk: room for 64 blocks
}

TEST(BlockPool, RoundsOddSizesUpToACacheLine) {
  BlockPool pool(100);
  EXPECT_EQ(pool.block_bytes(), 128U);
  auto* a = static_cast<char*>(pool.allocate(100, 2));
  auto* b = static_cast<char*>(pool.allocate(100, 2));
  EXPECT_EQ(std::max(a, b) - std::min(a, b), 128);
  pool.deallocate(a, 100, 2);
  pool.deallocate(b, 100, 2);
}

TEST(BlockPool, OtherSizesAndAlignmentsGoUpstream) {
  CountingResource up;
  BlockPool pool(4096, &up);
  void* small = pool.allocate(100, 8);
  void* over_aligned = pool.allocate(4096, 128);
  EXPECT_EQ(up.allocations, 2);
  pool.deallocate(small, 100, 8);
  pool.deallocate(over_aligned, 4096, 128);
  EXPECT_EQ(up.deallocations, 2);
  EXPECT_EQ(pool.reserved_bytes(), 0U);  // no chunk taken for what went elsewhere
}

TEST(BlockPool, ChunksDoubleFromAFewBlocksUpToHugePages) {
  BlockPool pool(64);
  std::vector<void*> blocks;
  for (int i = 0; i < 64; ++i) blocks.push_back(pool.allocate(64, 2));
  EXPECT_EQ(pool.reserved_bytes(), 4096U);  // a small floor's tables stay small
  EXPECT_FALSE(pool.huge_pages_advised());
  blocks.push_back(pool.allocate(64, 2));
  EXPECT_EQ(pool.reserved_bytes(), 4096U + 8192U);
  // 4 KiB, 8 KiB, ... 1 MiB hold 2 MiB - 4 KiB; the next chunk is a huge page.
  while (pool.reserved_bytes() < kHugePage) blocks.push_back(pool.allocate(64, 2));  // the last one opened it
  EXPECT_EQ(pool.reserved_bytes(), kHugePage - 4096U + kHugePage);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(blocks.back()) % kHugePage, 0U);
  for (void* b : blocks) pool.deallocate(b, 64, 2);
}

TEST(BlockPool, GrowsByWholeHugePageAlignedChunks) {
  BlockPool pool(40000);  // 64 blocks need more than one huge page
  std::vector<void*> blocks;
  std::set<void*> distinct;
  for (int i = 0; i < 200; ++i) {
    blocks.push_back(pool.allocate(40000, 2));
    distinct.insert(blocks.back());
    std::memset(blocks.back(), i, 40000);
  }
  EXPECT_EQ(distinct.size(), blocks.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) {  // no block overlaps the next one written
    EXPECT_EQ(static_cast<unsigned char*>(blocks[i])[39999], static_cast<unsigned char>(i));
  }
  EXPECT_EQ(pool.reserved_bytes() % kHugePage, 0U);
  EXPECT_GE(pool.reserved_bytes(), 200U * pool.block_bytes());
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(blocks.front()) % kHugePage, 0U);  // a chunk starts on a huge page
  for (void* b : blocks) pool.deallocate(b, 40000, 2);
}

TEST(BlockPool, APmrVectorOfOneBlockLivesInThePool) {
  CountingResource up;
  BlockPool pool(1000 * sizeof(std::uint16_t), &up);
  {
    std::pmr::vector<std::uint16_t> words(&pool);
    words.assign(1000, 0xFFFF);
    EXPECT_EQ(up.allocations, 0);
    EXPECT_EQ(pool.reserved_bytes(), 64U * 2048U);
    std::pmr::vector<std::uint16_t> grown(&pool);
    for (int i = 0; i < 10; ++i) grown.push_back(1);  // its capacities are not a block's
    EXPECT_GT(up.allocations, 0);
  }
  EXPECT_EQ(up.allocations, up.deallocations);
}

TEST(BlockPool, TwoThreadsTakeAndGiveBackBlocks) {
  BlockPool pool(256);
  auto churn = [&pool](unsigned char mark) {
    std::vector<unsigned char*> held;
    for (int i = 0; i < 20000; ++i) {
      auto* p = static_cast<unsigned char*>(pool.allocate(256, 2));
      std::memset(p, mark, 256);
      held.push_back(p);
      if (held.size() > 50) {
        for (unsigned char* q : held) {
          if (q[0] != mark || q[255] != mark) ADD_FAILURE() << "a block was handed out twice";
          pool.deallocate(q, 256, 2);
        }
        held.clear();
      }
    }
    for (unsigned char* q : held) pool.deallocate(q, 256, 2);
  };
  std::thread other(churn, 1);
  churn(2);
  other.join();
}

#if defined(__SANITIZE_ADDRESS__)
TEST(BlockPoolDeathTest, AddressSanitizerSeesAFreedBlockUsed) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        BlockPool pool(512);
        auto* p = static_cast<volatile char*>(pool.allocate(512, 2));
        pool.deallocate(const_cast<char*>(p), 512, 2);
        p[100] = 1;
      },
      "use-after-poison");
}
#endif

}  // namespace
}  // namespace afada
