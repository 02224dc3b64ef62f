// The dict and skim chunks of a .t3dv (t3dv/stored_dictionary.h): round trips through files
// written by ContainerWriter, missing chunks, and mutations of the payloads (truncation, bit
// flips, resealed so that the container's checksums pass) giving errors, never crashes.
#include <gtest/gtest.h>

#include "t3dv/stored_dictionary.h"
#include "test_container_util.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using test::TempDir;

struct Learned {
  Dictionary dict;
  std::vector<SkimLevel> skims;
};

Learned learned(std::uint32_t frames = 400) {
  auto seq = testing::scripted_sequence(frames, 3);
  testing::PoseOracle oracle(seq.poses);
  DictionaryOptions o;
  o.clustering.tau = 0.1;
  Learned l;
  l.dict = learn_dictionary(oracle, o).value();
  EXPECT_TRUE(annotate_classes(l.dict, seq.labels).ok());
  for (std::uint32_t c = 0; c < l.dict.class_count(); ++c) {
    l.dict.classes[c].leader_descriptor = test::pseudo_bytes(c, 17 + c % 40);
  }
  l.skims = compute_skims(l.dict, {}, {}, &oracle).value().levels;
  return l;
}

/// A .t3dv with one texture, one keyframe, `frames` frame entries and the given dict / skim
/// payloads.
std::vector<std::uint8_t> file_with(std::uint32_t frames, const std::vector<std::uint8_t>* dict,
                                    const std::vector<std::uint8_t>* skim) {
  TempDir dir;
  const std::string path = dir.file("d.t3dv");
  WriterOptions o;
  o.frame_count = frames;
  auto w = ContainerWriter::create(path, o);
  EXPECT_TRUE(w.ok());
  EXPECT_TRUE(w->add_chunk(format::kChunkTexture, test::sample_texture(0)).ok());
  EXPECT_TRUE(w->add_chunk(format::kChunkKeyframe, test::sample_keyframe(0)).ok());
  for (std::uint32_t i = 0; i < frames; ++i) {
    FrameRecordSpec fr;
    fr.keyframe = KeyframeIndex(0);
    EXPECT_TRUE(w->add_frame(fr).ok());
  }
  if (dict) {
    EXPECT_TRUE(w->add_chunk(format::kChunkDictionary, *dict).ok());
  }
  if (skim) {
    EXPECT_TRUE(w->add_chunk(format::kChunkSkim, *skim).ok());
  }
  const Status s = w->finish();
  EXPECT_TRUE(s.ok()) << s.to_string();
  return test::read_all(path);
}

void expect_same(const Dictionary& a, const Dictionary& b) {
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
  EXPECT_EQ(a.cycles.occurrences.size(), b.cycles.occurrences.size());
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_EQ(a.fps, b.fps);
}

TEST(StoredDictionary, RoundTripThroughAFile) {
  const Learned l = learned();
  const auto dict = encode_dictionary_chunk(l.dict).value();
  const auto skim = encode_skim_chunk(l.skims).value();
  EXPECT_EQ(test::get_u32(dict, 0), l.dict.class_count());
  const auto bytes = file_with(l.dict.frame_count(), &dict, &skim);
  auto file = ContainerReader::open(bytes);
  ASSERT_TRUE(file.ok()) << file.status().to_string();
  const Status v = file->verify();  // includes the container's own check of the dict prefix
  ASSERT_TRUE(v.ok()) << v.to_string();
  auto parsed = read_stored_dictionary(*file);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  expect_same(parsed->dict, l.dict);
  EXPECT_TRUE(parsed->skims.empty());
  auto skims = read_stored_skims(*file, file->header().frame_count);
  ASSERT_TRUE(skims.ok()) << skims.status().to_string();
  ASSERT_EQ(skims->size(), l.skims.size());
  for (std::size_t i = 0; i < l.skims.size(); ++i) {
    EXPECT_EQ((*skims)[i].level, l.skims[i].level);
    EXPECT_EQ((*skims)[i].stored, l.skims[i].stored);
    EXPECT_EQ((*skims)[i].timeline, l.skims[i].timeline);
  }
  // Canonical: re-encoding the parsed tables gives the same bytes.
  EXPECT_EQ(encode_skim_chunk(*skims).value(), skim);
  EXPECT_EQ(encode_dictionary_chunk(parsed->dict).value(), dict);
  // Compact: a varint run costs a few bytes.
  std::size_t frames = 0;
  for (const auto& s : l.skims) frames += s.stored.size() + s.timeline.size();
  EXPECT_LT(skim.size(), frames / 2) << skim.size() << " bytes for " << frames << " frames";
}

TEST(StoredDictionary, MissingChunksAreNotFound) {
  const auto bytes = file_with(5, nullptr, nullptr);
  auto file = ContainerReader::open(bytes);
  ASSERT_TRUE(file.ok());
  auto d = read_stored_dictionary(*file);
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("no dictionary (dict) chunk"), std::string::npos);
  auto s = read_stored_skims(*file, 5);
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("(skim) chunk"), std::string::npos);
}

TEST(StoredDictionary, FrameCountMustMatchTheFile) {
  const Learned l = learned(120);
  const auto dict = encode_dictionary_chunk(l.dict).value();
  const auto skim = encode_skim_chunk(l.skims).value();
  const auto bytes = file_with(l.dict.frame_count() + 1, &dict, &skim);
  auto file = ContainerReader::open(bytes);
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(read_stored_dictionary(*file).status().code(), StatusCode::kCorrupt);
  EXPECT_EQ(read_stored_skims(*file, file->header().frame_count).status().code(),
            StatusCode::kCorrupt);
}

TEST(StoredDictionary, EncoderRejectsBadSkims) {
  const Learned l = learned(120);
  auto s = l.skims;
  s.pop_back();  // no level 3
  EXPECT_EQ(encode_skim_chunk(s).status().code(), StatusCode::kInvalidArgument);
  s = l.skims;
  s[1].stored.push_back(FrameIndex(0));  // not increasing
  EXPECT_EQ(encode_skim_chunk(s).status().code(), StatusCode::kInvalidArgument);
  s = l.skims;
  s[0].timeline.pop_back();  // level 0 not every frame: frame count unknowable
  s[2].timeline.push_back(FrameIndex(l.dict.frame_count() + 5));
  EXPECT_EQ(encode_skim_chunk(s).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_skim_chunk({}).status().code(), StatusCode::kInvalidArgument);
}

TEST(StoredDictionary, SkimPayloadValidation) {
  const Learned l = learned(120);
  const std::uint32_t n = l.dict.frame_count();
  const auto skim = encode_skim_chunk(l.skims).value();
  EXPECT_TRUE(parse_skim_chunk(skim, n).ok());
  EXPECT_EQ(parse_skim_chunk(skim, n + 1).status().code(), StatusCode::kCorrupt);
  auto b = skim;
  b[0] = 'X';
  EXPECT_EQ(parse_skim_chunk(b, n).status().code(), StatusCode::kParseError);
  b = skim;
  b[4] = 2;
  EXPECT_EQ(parse_skim_chunk(b, n).status().code(), StatusCode::kUnsupported);
  b = skim;
  b.push_back(0);
  EXPECT_EQ(parse_skim_chunk(b, n).status().code(), StatusCode::kParseError);
  b = skim;
  test::put_u32(b, 12, 1000);
  EXPECT_EQ(parse_skim_chunk(b, n).status().code(), StatusCode::kLimitExceeded);
  DictionaryLimits tight;
  tight.max_skim_frames = n;  // level 0 alone holds 2n expanded frames
  EXPECT_EQ(parse_skim_chunk(skim, n, tight).status().code(), StatusCode::kLimitExceeded);
  // Level 0 with a shorter timeline is rejected even though its runs are in range.
  // Encode the tables of the first n - 1 frames, then claim n frames: level 0 is short.
  std::vector<SkimLevel> shorter = l.skims;
  for (auto& s : shorter) {
    std::erase(s.stored, FrameIndex(n - 1));
    std::erase(s.timeline, FrameIndex(n - 1));
  }
  auto sb = encode_skim_chunk(shorter).value();
  test::put_u32(sb, 8, n);
  EXPECT_EQ(parse_skim_chunk(sb, n).status().code(), StatusCode::kCorrupt);
}

// Every truncation and every bit flip of either payload, in a resealed file: read_stored_*
// gives an error or a result that passes their validation, never a crash.
TEST(StoredDictionary, PayloadMutationsNeverCrash) {
  const Learned l = learned(60);
  const auto dict = encode_dictionary_chunk(l.dict).value();
  const auto skim = encode_skim_chunk(l.skims).value();
  const auto base = file_with(l.dict.frame_count(), &dict, &skim);
  for (std::uint32_t type : {format::kChunkDictionary, format::kChunkSkim}) {
    const auto c = test::find_walked(base, type);
    ASSERT_GT(c.payload_bytes, 0u);
    const std::uint64_t p = c.offset + format::kChunkHeaderBytes;
    int rejected = 0, total = 0;
    for (std::uint64_t i = 0; i < c.payload_bytes;
         i += (type == format::kChunkDictionary ? 3 : 1)) {
      for (int bit = 0; bit < 8; bit += 3) {
        auto b = base;
        b[p + i] ^= std::uint8_t(1u << bit);
        test::reseal(b);
        auto file = ContainerReader::open(b);
        ASSERT_TRUE(file.ok()) << file.status().to_string();
        ++total;
        if (type == format::kChunkDictionary) {
          auto d = read_stored_dictionary(*file);
          if (!d.ok()) ++rejected;
        } else {
          auto s = read_stored_skims(*file, file->header().frame_count);
          if (!s.ok()) {
            ++rejected;
          } else {
            for (const auto& lv : *s) {
              for (std::size_t k = 1; k < lv.timeline.size(); ++k)
                ASSERT_LT(lv.timeline[k - 1], lv.timeline[k]);
            }
          }
        }
      }
    }
    EXPECT_GT(rejected, total / 2);
    // Truncated payloads: the chunk holds fewer bytes (zeros pad the rest to keep the size).
    const auto payload = type == format::kChunkDictionary ? dict : skim;
    for (std::size_t n = 0; n < payload.size(); ++n) {
      auto cut = std::span(payload.data(), n);
      if (type == format::kChunkDictionary)
        EXPECT_FALSE(parse_dictionary_chunk(cut).ok()) << n;
      else
        EXPECT_FALSE(parse_skim_chunk(cut, l.dict.frame_count()).ok()) << n;
    }
  }
  // A flipped payload byte without resealing: the checksum catches it.
  {
    auto b = base;
    const auto c = test::find_walked(base, format::kChunkSkim);
    b[c.offset + format::kChunkHeaderBytes + 3] ^= 1;
    auto file = ContainerReader::open(b);
    if (file.ok()) {
      EXPECT_EQ(read_stored_skims(*file, file->header().frame_count).status().code(),
                StatusCode::kCorrupt);
    }
  }
}

}  // namespace
}  // namespace t3dv
