// The dictionary payload: round trip, and damaged bytes (every truncation, every byte flipped)
// give errors, never a crash.
#include <gtest/gtest.h>

#include "t3dv/dictionary_io.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using testing::PoseOracle;
using testing::scripted_sequence;

struct Fixture {
  Dictionary dict;
  SkimTables skims;
};

Fixture make(std::uint32_t frames) {
  const auto seq = scripted_sequence(frames, 4);
  PoseOracle oracle(seq.poses);
  Fixture f;
  f.dict = *learn_dictionary(oracle, {});
  EXPECT_TRUE(annotate_classes(f.dict, seq.labels).ok());
  for (std::uint32_t c = 0; c < f.dict.class_count(); ++c)
    f.dict.classes[c].leader_descriptor.assign(c % 7, std::uint8_t(c));
  f.skims = *compute_skims(f.dict, {}, {}, &oracle);
  return f;
}

void expect_equal(const Dictionary& a, const Dictionary& b) {
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.frame_class, b.frame_class);
  ASSERT_EQ(a.class_count(), b.class_count());
  for (std::uint32_t c = 0; c < a.class_count(); ++c) {
    EXPECT_EQ(a.classes[c].leader, b.classes[c].leader);
    EXPECT_EQ(a.classes[c].size, b.classes[c].size);
    EXPECT_EQ(a.classes[c].label, b.classes[c].label);
    EXPECT_EQ(a.classes[c].label_confidence, b.classes[c].label_confidence);
    EXPECT_EQ(a.classes[c].leader_descriptor, b.classes[c].leader_descriptor);
  }
  EXPECT_EQ(a.graph.counts(), b.graph.counts());
  ASSERT_EQ(a.cycles.occurrences.size(), b.cycles.occurrences.size());
  for (std::size_t i = 0; i < a.cycles.occurrences.size(); ++i) {
    const auto &x = a.cycles.occurrences[i], &y = b.cycles.occurrences[i];
    EXPECT_EQ(x.first, y.first);
    EXPECT_EQ(x.last, y.last);
    EXPECT_EQ(x.junction, y.junction);
    EXPECT_EQ(x.size, y.size);
    EXPECT_DOUBLE_EQ(x.relevance, y.relevance);
    EXPECT_EQ(x.cycle, y.cycle);
  }
  EXPECT_EQ(a.cycles.cycles.size(), b.cycles.cycles.size());
}

TEST(DictionaryIo, RoundTrip) {
  Fixture f = make(1200);
  auto bytes = serialize_dictionary(f.dict, &f.skims.levels);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  auto p = parse_dictionary(*bytes);
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  expect_equal(f.dict, p->dict);
  ASSERT_EQ(p->skims.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(p->skims[i].level, f.skims.levels[i].level);
    EXPECT_EQ(p->skims[i].stored, f.skims.levels[i].stored);
    EXPECT_EQ(p->skims[i].timeline, f.skims.levels[i].timeline);
  }
  // Serialising the parsed dictionary gives the same bytes.
  auto again = serialize_dictionary(p->dict, &p->skims);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *bytes);
  // Without skims.
  auto no_skims = serialize_dictionary(f.dict, nullptr);
  ASSERT_TRUE(no_skims.ok());
  auto p2 = parse_dictionary(*no_skims);
  ASSERT_TRUE(p2.ok());
  EXPECT_TRUE(p2->skims.empty());
}

TEST(DictionaryIo, EveryTruncationIsAnError) {
  Fixture f = make(300);
  auto bytes = *serialize_dictionary(f.dict, &f.skims.levels);
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    auto p = parse_dictionary(std::span<const std::uint8_t>(bytes.data(), len));
    ASSERT_FALSE(p.ok()) << "truncated to " << len;
    EXPECT_NE(p.status().message().find("byte"), std::string::npos) << p.status().message();
  }
  bytes.push_back(0);
  auto trailing = parse_dictionary(bytes);
  ASSERT_FALSE(trailing.ok());
  EXPECT_NE(trailing.status().message().find("trailing"), std::string::npos);
}

TEST(DictionaryIo, FlippedBytesNeverCrash) {
  Fixture f = make(300);
  const auto bytes = *serialize_dictionary(f.dict, &f.skims.levels);
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (std::uint8_t mask : {0x01, 0x80, 0xFF}) {
      auto b = bytes;
      b[i] ^= mask;
      auto p = parse_dictionary(b);
      if (!p.ok()) {
        ++rejected;
        continue;
      }
      // Accepted damage must still be a consistent dictionary (it re-serialises).
      EXPECT_TRUE(serialize_dictionary(p->dict, &p->skims).ok()) << "byte " << i;
    }
  }
  EXPECT_GT(rejected, bytes.size());  // most damage is detected
}

TEST(DictionaryIo, HeaderErrorsAndLimits) {
  Fixture f = make(200);
  auto bytes = *serialize_dictionary(f.dict, &f.skims.levels);
  auto b = bytes;
  b[0] = 'X';
  EXPECT_EQ(parse_dictionary(b).status().code(), StatusCode::kParseError);
  b = bytes;
  b[4] = 9;  // version
  EXPECT_EQ(parse_dictionary(b).status().code(), StatusCode::kUnsupported);
  DictionaryLimits small;
  small.max_frames = 100;
  EXPECT_EQ(parse_dictionary(bytes, small).status().code(), StatusCode::kLimitExceeded);
  small = {};
  small.max_descriptor_bytes = 10;
  EXPECT_EQ(parse_dictionary(bytes, small).status().code(), StatusCode::kLimitExceeded);
  small = {};
  small.max_skim_levels = 2;
  EXPECT_EQ(parse_dictionary(bytes, small).status().code(), StatusCode::kLimitExceeded);
  // A hostile header: huge counts in a few bytes are rejected before allocating.
  std::vector<std::uint8_t> hostile(bytes.begin(), bytes.begin() + 32);
  for (int i = 8; i < 16; ++i) hostile[i] = 0xFF;
  EXPECT_FALSE(parse_dictionary(hostile).ok());
  // An empty dictionary round-trips.
  Dictionary empty;
  auto e = serialize_dictionary(empty, nullptr);
  ASSERT_TRUE(e.ok());
  auto pe = parse_dictionary(*e);
  ASSERT_TRUE(pe.ok());
  EXPECT_EQ(pe->dict.frame_count(), 0u);
}

TEST(DictionaryIo, InconsistentDictionaryIsNotWritten) {
  Fixture f = make(200);
  Dictionary d = f.dict;
  d.frame_class[5] = ClusterIndex(d.class_count() + 3);
  EXPECT_FALSE(serialize_dictionary(d, nullptr).ok());
  d = f.dict;
  d.classes[0].size += 1;
  EXPECT_FALSE(serialize_dictionary(d, nullptr).ok());
  std::vector<SkimLevel> bad{{0, {FrameIndex(3), FrameIndex(2)}, {}}};
  EXPECT_FALSE(serialize_dictionary(f.dict, &bad).ok());
}

}  // namespace
}  // namespace t3dv
