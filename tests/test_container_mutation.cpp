// Mutation tests: a valid sample truncated at every byte offset, and with every bit of the file
// header, index and trailer (and a sample of the other bits) flipped. verify must fail on each;
// open and every read must never crash (these also run under ASan/UBSan) and never allocate more
// than the file's size plus a small constant.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "t3dv/container.h"
#include "test_container_util.h"

// --- allocation watch: the largest single allocation while a test scope is active ------------
namespace {
std::atomic<bool> g_watch{false};
std::atomic<std::size_t> g_largest{0};
void note(std::size_t n) {
  if (!g_watch.load(std::memory_order_relaxed)) return;
  std::size_t cur = g_largest.load(std::memory_order_relaxed);
  while (n > cur && !g_largest.compare_exchange_weak(cur, n)) {
  }
}
void* checked_malloc(std::size_t n) {
  note(n);
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  return checked_malloc(n);
}
void* operator new[](std::size_t n) {
  return checked_malloc(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note(n);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note(n);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace t3dv {
namespace {

using namespace test;

struct AllocationWatch {
  AllocationWatch() {
    g_largest = 0;
    g_watch = true;
  }
  ~AllocationWatch() { g_watch = false; }
  std::size_t largest() const { return g_largest.load(); }
};

/// Opens, reads everything reachable and verifies. Returns whether verify succeeded; never
/// crashes on any input.
bool exercise(std::span<const std::uint8_t> bytes) {
  auto r = ContainerReader::open(bytes);
  if (!r.ok()) {
    EXPECT_FALSE(r.status().message().empty());
    return false;
  }
  for (std::uint32_t i = 0; i < r->chunks().size(); ++i) (void)r->read_chunk(i);
  for (std::uint32_t k = 0; k < r->keyframe_count(); ++k) {
    auto p = r->read_keyframe(KeyframeIndex(k));
    if (p.ok()) (void)parse_keyframe_chunk(*p, r->texture_count());
  }
  for (std::uint32_t t = 0; t < r->texture_count(); ++t) {
    auto p = r->read_texture(t);
    if (p.ok()) (void)parse_texture_chunk(*p);
  }
  for (std::uint32_t i = 0; i < r->header().frame_count; ++i) {
    const FrameEntry e = r->frame(FrameIndex(i));
    EXPECT_LT(e.keyframe.value(), r->keyframe_count());
    for (std::uint32_t s = 0; s < r->record_slots(); ++s) (void)r->read_record(FrameIndex(i), s);
  }
  return r->verify().ok();
}

// Allocations may reach the file's size (one payload) plus bookkeeping; never more.
constexpr std::size_t kSlack = 64 * 1024;

TEST(ContainerMutation, TruncationAtEveryOffsetIsDetectedAtOpen) {
  for (bool faststart : {false, true}) {
    SampleSpec spec;
    spec.faststart = faststart;
    const auto b = sample_bytes(spec);
    ASSERT_FALSE(b.empty());
    AllocationWatch watch;
    for (std::size_t n = 0; n < b.size(); ++n) {
      auto r = ContainerReader::open(std::span<const std::uint8_t>(b.data(), n));
      ASSERT_FALSE(r.ok()) << "truncated to " << n << " bytes";
    }
    EXPECT_LE(watch.largest(), b.size() + kSlack);
  }
}

void flip_and_check(const std::vector<std::uint8_t>& b, std::uint64_t first, std::uint64_t last,
                    std::uint64_t step, std::size_t& flips) {
  std::vector<std::uint8_t> m = b;
  for (std::uint64_t bit = first * 8; bit < last * 8; bit += step) {
    m[bit / 8] ^= std::uint8_t(1u << (bit % 8));
    ASSERT_FALSE(exercise(m)) << "verify accepted a flipped bit " << bit % 8 << " of byte "
                              << bit / 8;
    m[bit / 8] ^= std::uint8_t(1u << (bit % 8));
    ++flips;
  }
}

TEST(ContainerMutation, EveryFlippedBitOfHeaderIndexAndTrailerFailsVerify) {
  for (bool faststart : {false, true}) {
    SampleSpec spec;
    spec.faststart = faststart;
    const auto b = sample_bytes(spec);
    ASSERT_TRUE(exercise(b));
    const auto index = find_walked(b, format::kChunkIndex);
    const auto trailer = find_walked(b, format::kChunkTrailer);
    ASSERT_NE(index.offset, 0u);
    std::size_t flips = 0;
    AllocationWatch watch;
    // Preamble + HEAD chunk.
    flip_and_check(b, 0,
                   format::kPreambleBytes + format::kChunkHeaderBytes + format::kHeadPayloadBytes,
                   1, flips);
    // INDX chunk with its padding.
    const std::uint64_t index_end = index.offset + format::kChunkHeaderBytes + index.payload_bytes +
                                    ((8 - (index.payload_bytes & 7)) & 7);
    flip_and_check(b, index.offset, index_end, 1, flips);
    // Trailer.
    flip_and_check(b, trailer.offset, b.size(), 1, flips);
    // A sample of everything else (every 7th bit: all bit positions, most bytes).
    flip_and_check(b, 0, b.size(), 7, flips);
    EXPECT_LE(watch.largest(), b.size() + kSlack);
    EXPECT_GT(flips, 8 * (index_end - index.offset));
  }
}

TEST(ContainerMutation, EveryByteOfAPayloadChunkIsCoveredByVerify) {
  // Every bit of one stream chunk and one texture (lazy checks: open may pass, verify not).
  const auto b = sample_bytes();
  std::size_t flips = 0;
  for (std::uint32_t type : {format::kChunkTransforms, format::kChunkTexture}) {
    const auto c = find_walked(b, type);
    flip_and_check(
        b, c.offset,
        c.offset + format::kChunkHeaderBytes + c.payload_bytes + ((8 - (c.payload_bytes & 7)) & 7),
        1, flips);
  }
  EXPECT_GT(flips, 0u);
}

TEST(ContainerMutation, RandomOverwritesNeverCrash) {
  // Multi-byte damage (random values over 1-8 bytes) exercises the range checks with values a
  // single flip does not reach; checksums are resealed so the parsers see the damage.
  const auto b = sample_bytes();
  std::uint64_t s = 12345;
  auto next = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return s >> 33;
  };
  AllocationWatch watch;
  for (int i = 0; i < 3000; ++i) {
    auto m = b;
    const std::size_t at = next() % m.size();
    const std::size_t n = 1 + next() % 8;
    for (std::size_t k = 0; k < n && at + k < m.size(); ++k) m[at + k] = std::uint8_t(next());
    if (i % 2) reseal(m);
    (void)exercise(m);
  }
  EXPECT_LE(watch.largest(), b.size() + kSlack);
}

}  // namespace
}  // namespace t3dv
