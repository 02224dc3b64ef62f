// The decode rules of a derived keyframe (t3dv/internal/derived_keyframe.h): the predictor's
// support, the prediction and the derived rest. The record's layout is in payloads.cpp and
// payloads_write.cpp beside the other records'.
#include "t3dv/internal/derived_keyframe.h"

#include <algorithm>

#include "t3dv/format.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {

LowerNeighbours lower_neighbours(std::span<const Triangle> triangles, std::size_t vertex_count) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (vertex, lower neighbour)
  pairs.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles) {
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t u = t[a], v = t[(a + 1) % 3];
      if (u != v) pairs.push_back({std::max(u, v), std::min(u, v)});
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  LowerNeighbours out;
  out.begin.assign(vertex_count + 1, 0);
  for (const auto& p : pairs) ++out.begin[p.first + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) out.begin[v + 1] += out.begin[v];
  out.neighbours.reserve(pairs.size());
  for (const auto& p : pairs) out.neighbours.push_back(p.second);
  return out;
}

std::int32_t predicted_code(const LowerNeighbours& lower,
                            std::span<const std::array<std::int32_t, 3>> codes, std::uint32_t v,
                            int c) {
  const std::uint32_t first = lower.begin[v], end = lower.begin[v + 1];
  if (first == end) return 0;
  std::int64_t sum = 0;
  for (std::uint32_t i = first; i < end; ++i) sum += codes[lower.neighbours[i]][c];
  const std::int64_t n = end - first;
  // floor((2·sum + n) / (2·n)): the mean rounded half up, in integers so that every decoder
  // predicts the same code.
  const std::int64_t num = 2 * sum + n, den = 2 * n;
  std::int64_t q = num / den;
  if ((num % den != 0) && (num < 0)) --q;
  return std::int32_t(q);
}

void derived_rest(std::span<const Vec3f> base_rest, const SkinBinding& base_skin,
                  const DerivedKeyframeRecord& record, std::span<Vec3f> out) {
  const std::vector<RigidTransform> transforms = dequantize_transforms(record.transforms);
  std::vector<BoneMatrix> bones(transforms.size());
  for (std::size_t n = 0; n < transforms.size(); ++n)
    bones[n] = bone_matrix(transforms[n], base_skin.bone_pivots[n]);
  skin_positions(base_rest, base_skin, bones, out);
  for (std::size_t v = 0; v < base_rest.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const float d = float(record.codes[v][c]) * record.step;
      out[v][c] = out[v][c] + d;
    }
  }
}

std::optional<std::uint32_t> derived_keyframe_base(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kDerivedPrefixBytes) return std::nullopt;
  return byte_codec::load_u32(bytes.data());
}

}  // namespace t3dv
