// The residual chain walk (spec/reconstruction.md §4); see residual_chain.h.
#include "t3dv/internal/residual_chain.h"

#include <cstring>
#include <string>

#include "t3dv/internal/codec_payloads.h"

namespace t3dv {

namespace f = format;

namespace {

std::string frame_at(FrameIndex i) {
  return "frame " + std::to_string(i.value());
}

/// Steps compare by their bits: the chain's records must store the same float.
bool same_step(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

Status decode_residual_chain(const ContainerReader& reader, FrameIndex i, std::uint32_t vertices,
                             std::uint64_t max_midpoints, DecodedResidual& r) {
  const FrameEntry entry = reader.frame(i);
  if (!entry.residual_intra.valid())
    return corrupt(frame_at(i) + " has a residual record but no residual intra frame");
  if (r.frame == i) return {};
  // The cached residual is invalid until this frame's is complete: a walk that fails below
  // (a corrupt base) must not leave this frame's subdivision state under another frame's number.
  const FrameIndex cached = r.frame;
  r.frame = FrameIndex::invalid();
  r.subdivision = 0;
  const f::Reserved rule = f::reserved_rule(reader.header().version_minor);
  // Walk back to the intra record (bounded by the frame numbers, which strictly decrease).
  std::vector<ResidualRecord> chain;
  FrameIndex at = i;
  while (true) {
    if (at == cached && !chain.empty() && reader.frame(at).keyframe == entry.keyframe)
      break;  // reuse the cached decoded residual
    const FrameEntry e = reader.frame(at);
    if (e.keyframe != entry.keyframe)
      return corrupt(frame_at(i) + " (RESD): residual base " + frame_at(at) +
                     " uses another keyframe");
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes,
                          reader.read_record(at, f::kSlotResiduals));
    if (bytes.empty())
      return corrupt(frame_at(i) + " (RESD): residual base " + frame_at(at) + " has no record");
    auto rec = parse_residual_record(bytes, vertices, max_midpoints, rule);
    if (!rec.ok()) return rec.status().with_context(frame_at(at) + " (RESD)");
    if (!chain.empty() && !same_step(rec->step, chain.back().step))
      return corrupt(frame_at(at) + " (RESD): step differs from the frame predicted from it");
    const bool intra = rec->kind == f::kResidualIntra;
    const FrameIndex base = rec->base;
    if (chain.empty()) {  // frame i's own record: its subdivision (never predicted)
      r.subdivision = rec->subdivision;
      r.midpoint_step = rec->midpoint_step;
      r.midpoints.swap(rec->midpoints);
    } else {
      // Only frame i's own midpoints are used: a base's block is released at once, so a long
      // chain of subdivided bases holds no more than their vertex values.
      std::vector<std::int32_t>().swap(rec->midpoints);
    }
    chain.push_back(std::move(rec).value());
    if (intra) {
      if (entry.residual_intra != at)
        return corrupt(frame_at(i) + ": its residual chain starts at " + frame_at(at) +
                       ", the index says " + frame_at(entry.residual_intra));
      break;
    }
    if (!(base < at))
      return corrupt(frame_at(at) + " (RESD): base frame " + std::to_string(base.value()) +
                     " does not precede it");
    at = base;
  }
  // Apply from the oldest record forward.
  std::size_t start = chain.size();
  if (chain.back().kind == f::kResidualIntra) {
    r.values = chain.back().values;
    start = chain.size() - 1;
  } else if (!same_step(r.step, chain.back().step)) {
    return corrupt(frame_at(cached) + " (RESD): step differs from the frame predicted from it");
  }
  for (std::size_t c = start; c-- > 0;) {
    const std::int32_t* vals = chain[c].values.data();
    std::int32_t* acc = r.values.data();
    // Both terms are within ±kResidualMaxUnits (parsed, or checked by the previous step), so
    // the sum cannot overflow; the range is checked after the (vectorisable) loop.
    bool out_of_range = false;
    for (std::uint32_t v = 0; v < vertices; ++v) {
      const std::int32_t sum = acc[v] + vals[v];
      out_of_range |= (sum > f::kResidualMaxUnits) | (sum < -f::kResidualMaxUnits);
      acc[v] = sum;
    }
    if (out_of_range) {
      std::uint32_t v = 0;
      while (acc[v] <= f::kResidualMaxUnits && acc[v] >= -f::kResidualMaxUnits) ++v;
      return corrupt(frame_at(i) + " (RESD): accumulated residual of vertex " + std::to_string(v) +
                     " out of range");
    }
  }
  r.frame = i;
  r.step = chain.front().step;
  return {};
}

}  // namespace t3dv
