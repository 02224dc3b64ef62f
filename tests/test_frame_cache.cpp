// The encoder's per-frame cache: hits return what was made, the byte budget holds with least
// recently used eviction, errors are not cached, and concurrent use is safe.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "frame_cache.h"

namespace t3dv::encoder_detail {
namespace {

struct Value {
  std::vector<char> payload;
};

FrameCache<Value> cache(std::size_t budget) {
  return FrameCache<Value>(budget, [](const Value& v) { return v.payload.size(); });
}

std::function<Result<Value>()> make(std::size_t bytes, char fill, int* calls) {
  return [=]() -> Result<Value> {
    ++*calls;
    return Value{std::vector<char>(bytes, fill)};
  };
}

TEST(FrameCache, AHitReturnsTheValueMadeOnce) {
  auto c = cache(1 << 20);
  int calls = 0;
  auto a = c.get(3, make(100, 'a', &calls));
  auto b = c.get(3, make(100, 'b', &calls));
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(a->get(), b->get());
  EXPECT_EQ((*b)->payload[0], 'a');
}

TEST(FrameCache, EvictsTheLeastRecentlyUsedToStayInBudget) {
  const std::size_t each = 1000 + sizeof(Value);
  auto c = cache(2 * each);
  int calls = 0;
  ASSERT_TRUE(c.get(1, make(1000, '1', &calls)).ok());
  ASSERT_TRUE(c.get(2, make(1000, '2', &calls)).ok());
  ASSERT_TRUE(c.get(1, make(1000, 'x', &calls)).ok());  // 1 is now the most recent
  ASSERT_TRUE(c.get(3, make(1000, '3', &calls)).ok());  // evicts 2
  EXPECT_EQ(calls, 3);
  EXPECT_NE(c.find(1), nullptr);
  EXPECT_EQ(c.find(2), nullptr);
  EXPECT_NE(c.find(3), nullptr);
}

TEST(FrameCache, AValueOverTheBudgetIsReturnedButNotKept) {
  auto c = cache(500);
  int calls = 0;
  auto a = c.get(1, make(1000, 'a', &calls));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ((*a)->payload.size(), 1000u);
  EXPECT_EQ(c.find(1), nullptr);
  auto none = cache(0);
  ASSERT_TRUE(none.get(1, make(1, 'a', &calls)).ok());
  EXPECT_EQ(none.find(1), nullptr);
}

TEST(FrameCache, ErrorsAreReturnedAndNotCached) {
  auto c = cache(1 << 20);
  auto bad = c.get(4, []() -> Result<Value> { return io_error("frame_00004.obj: unreadable"); });
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("frame_00004.obj"), std::string::npos);
  EXPECT_EQ(c.find(4), nullptr);
  int calls = 0;
  EXPECT_TRUE(c.get(4, make(10, 'a', &calls)).ok());
  EXPECT_EQ(calls, 1);
}

TEST(FrameCache, ConcurrentUseReturnsEachFramesValueWithinTheBudget) {
  auto c = cache(64 * (100 + sizeof(Value)));
  std::atomic<int> made{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 2000; ++i) {
        const std::uint32_t frame = std::uint32_t((i * 7 + t) % 96);
        auto v = c.get(frame, [&]() -> Result<Value> {
          ++made;
          return Value{std::vector<char>(100, char(frame))};
        });
        ASSERT_TRUE(v.ok());
        ASSERT_EQ((*v)->payload[0], char(frame));
      }
    });
  }
  for (auto& th : threads) th.join();
  // 96 frames through a budget of 64: the bookkeeping under contention still evicts.
  int kept = 0;
  for (std::uint32_t frame = 0; frame < 96; ++frame) kept += c.find(frame) != nullptr;
  EXPECT_GT(kept, 0);
  EXPECT_LE(kept, 64);
  EXPECT_GT(made.load(), 96);  // evicted frames were made again
}

}  // namespace
}  // namespace t3dv::encoder_detail
