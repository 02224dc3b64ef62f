// What a player streaming a file needs before it can decode frame i, computed from the index
// alone (independently of the writer): the chunks holding the frame's records, the records of
// its interpolation anchors (XFRM kind 1, spec §7.3) and of its residual chain (RESD predicted
// records' base frames, §7.4), its keyframe's KFRM and SKIN and the TEXRs its materials name,
// plus HEAD and INDX. A frame is decodable once the last of those chunks has fully arrived.
#pragma once

#include <algorithm>
#include <cstdint>
#include <set>
#include <vector>

#include "t3dv/container.h"

namespace t3dv::test {

inline std::uint64_t chunk_end(const ChunkInfo& c) {
  return c.payload_offset() + c.payload_bytes + ((8 - (c.payload_bytes & 7)) & 7);
}

inline std::uint32_t record_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
         std::uint32_t(b[at + 3]) << 24;
}

/// The chunk indices frame i needs (sorted, unique). Records and keyframes that do not read or
/// parse add nothing beyond their own chunks.
inline std::vector<std::uint32_t> chunks_needed(const ContainerReader& r, std::uint32_t i) {
  std::set<std::uint32_t> need = {0, r.find_chunk(format::kChunkIndex)};
  const std::uint32_t n = r.header().frame_count;
  auto add_record = [&](std::uint32_t frame, std::uint32_t slot) {
    const FrameEntry e = r.frame(FrameIndex(frame));
    if (slot < e.records.size() && e.records[slot].present()) need.insert(e.records[slot].chunk);
  };
  add_record(i, format::kSlotTransforms);
  if (auto x = r.read_record(FrameIndex(i), format::kSlotTransforms);
      x.ok() && x->size() == format::kTransformInterpolatedBytes &&
      (*x)[0] == format::kTransformInterpolated) {
    for (std::uint32_t anchor : {record_u32(*x, 4), record_u32(*x, 8)})
      if (anchor < n) add_record(anchor, format::kSlotTransforms);
  }
  for (std::uint32_t j = i;;) {  // the residual chain: base frames strictly decrease
    add_record(j, format::kSlotResiduals);
    auto res = r.read_record(FrameIndex(j), format::kSlotResiduals);
    if (!res.ok() || res->size() < 16 || (*res)[0] != format::kResidualPredicted) break;
    const std::uint32_t base = record_u32(*res, 12);
    if (base >= j) break;
    j = base;
  }
  const std::uint32_t k = r.frame(FrameIndex(i)).keyframe.value();
  need.insert(r.find_chunk(format::kChunkKeyframe, k));
  if (const std::uint32_t skin = r.find_chunk(format::kChunkSkin, k); skin != format::kNone)
    need.insert(skin);
  if (auto kfrm = r.read_keyframe(KeyframeIndex(k)); kfrm.ok()) {
    if (auto kf = parse_keyframe_chunk(*kfrm, r.texture_count()); kf.ok())
      for (const SubmeshEntry& s : kf->submeshes)
        if (s.texture != format::kNone) need.insert(r.find_chunk(format::kChunkTexture, s.texture));
  }
  need.erase(format::kNone);
  return {need.begin(), need.end()};
}

/// Per frame, the number of leading file bytes after which it is decodable.
inline std::vector<std::uint64_t> ready_bytes(const ContainerReader& r) {
  std::vector<std::uint64_t> out;
  for (std::uint32_t i = 0; i < r.header().frame_count; ++i) {
    std::uint64_t end = 0;
    for (std::uint32_t c : chunks_needed(r, i)) end = std::max(end, chunk_end(r.chunks()[c]));
    out.push_back(end);
  }
  return out;
}

}  // namespace t3dv::test
