// skim_transcode: a .t3dv whose full timeline is a skim of another (spec/dictionary.md §14).
// Geometry is never re-encoded: chunks are copied, records copied or patched in place (the
// renumbered frame fields of spec/t3dv-format.md §7.3–7.4), and only records that refer to cut
// frames are rewritten (interpolated transforms materialised, predicted residuals made intra).
#include "t3dv/skim_transcode.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "t3dv/dictionary.h"
#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/derived_keyframe.h"
#include "t3dv/internal/residual_chain.h"
#include "t3dv/skim.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv {

namespace f = format;

namespace {

constexpr std::uint32_t kCut = 0xFFFFFFFFu;

std::string frame_at(std::uint32_t i) {
  return "frame " + std::to_string(i);
}

Status check_options(const std::string& input, const std::string& output,
                     const SkimTranscodeOptions& o) {
  if (int(o.level.has_value()) + int(o.target_ratio.has_value()) + int(o.timeline.has_value()) != 1)
    return invalid_argument("give exactly one of a skim level, a target ratio and a timeline");
  if (o.level && *o.level > 3)
    return invalid_argument("skim level " + std::to_string(*o.level) + " is not in 0..3");
  if (o.target_ratio && !(std::isfinite(*o.target_ratio) && *o.target_ratio >= 1.0))
    return invalid_argument("target ratio " + std::to_string(*o.target_ratio) +
                            " must be a finite number >= 1");
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool same = fs::exists(output, ec)
                        ? fs::equivalent(input, output, ec)
                        : fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
  if (same) return invalid_argument(output + ": the output must not be the input file");
  return {};
}

/// Skim tables of `dict` whose level-1 stored set is exactly `level1` (which must contain every
/// class run's first and last frames): level1_stored with an error that is 0 up to the next
/// frame of `level1` and 1 beyond reproduces it, so levels 2 and 3 and the cut list are those
/// of compute_skims with the default options.
Result<SkimTables> tables_with_level1(const Dictionary& dict,
                                      const std::vector<FrameIndex>& level1) {
  const std::uint32_t n = dict.frame_count();
  std::vector<std::uint32_t> next(n, n);  // next[a]: the first level-1 frame after a
  {
    std::uint32_t upcoming = n;
    std::vector<bool> in(n, false);
    for (FrameIndex s : level1) in[s.value()] = true;
    for (std::uint32_t t = n; t-- > 0;) {
      next[t] = upcoming;
      if (in[t]) upcoming = t;
    }
  }
  SkimOptions so;
  so.max_gap = std::numeric_limits<std::uint32_t>::max();
  auto error = [&](FrameIndex, FrameIndex a, FrameIndex b) {
    return b.value() <= next[a.value()] ? 0.0 : 1.0;
  };
  T3DV_ASSIGN_OR_RETURN(SkimTables tables, compute_skims(dict, so, error));
  if (tables.levels[1].stored != level1)
    return corrupt("the level-1 stored frames do not include every class run's first and last");
  return tables;
}

/// The transcoder's state over one opened input.
class Transcoder {
 public:
  Transcoder(const ContainerReader& in, const std::string& name) : in_(in), name_(name) {}

  Status run(const std::string& output, const SkimTranscodeOptions& options,
             SkimTranscodeSummary& summary);

 private:
  Status choose_timeline(const SkimTranscodeOptions& options, SkimTranscodeSummary& summary);
  Status load_keyframes();
  Status keep_base_chains();
  bool is_derived(std::uint32_t k) const {
    return in_.chunks()[in_.keyframe_chunk(KeyframeIndex(k))].type == f::kChunkDerivedKeyframe;
  }
  Result<std::vector<std::uint8_t>> transform_record(std::uint32_t out_frame, bool* stored,
                                                     bool* materialised);
  Result<std::vector<std::uint8_t>> residual_record(std::uint32_t out_frame,
                                                    FrameIndex* residual_intra, bool* made_intra);
  Result<TransformRecord> stored_record(std::uint32_t src);
  Result<Dictionary> output_dictionary() const;
  std::vector<FrameIndex> output_level1() const;

  const ContainerReader& in_;
  // Reserved fields of a newer-minor input are ignored, and written as zero: the output says
  // minor 0, whose readers reject them.
  const format::Reserved reserved_ = format::reserved_rule(in_.header().version_minor);
  bool newer_minor() const { return reserved_ == format::Reserved::kIgnore; }
  std::string name_;
  ParsedDictionary src_;
  std::vector<SkimLevel> src_skims_;
  std::vector<FrameIndex> timeline_;   // per output frame, its source frame
  std::vector<std::uint32_t> out_of_;  // per source frame, its output frame or kCut
  // Per source keyframe: its output index (kCut: unused), vertex and bone counts; for a derived
  // keyframe (format 2.0) its base, else kCut.
  std::vector<std::uint32_t> key_map_, vertices_, bones_, triangles_, base_;
  // Bound on a subdivided record's midpoints.
  std::uint64_t midpoint_bound(std::uint32_t key) const {
    return residual_midpoint_bound(triangles_[key]);
  }
  std::vector<std::uint32_t> texture_map_;
  std::vector<FrameIndex> new_intra_;  // per output frame, its residual intra frame
  // The last decoded source residual (chains run forward, so a chain is walked once).
  DecodedResidual decoded_;
};

Status Transcoder::choose_timeline(const SkimTranscodeOptions& options,
                                   SkimTranscodeSummary& summary) {
  const std::uint32_t n = in_.header().frame_count;
  T3DV_ASSIGN_OR_RETURN(src_, read_stored_dictionary(in_));
  T3DV_ASSIGN_OR_RETURN(src_skims_, read_stored_skims(in_, n));
  auto level_of = [&](std::uint32_t l) -> const SkimLevel* {
    for (const SkimLevel& s : src_skims_)
      if (s.level == l) return &s;
    return nullptr;
  };
  if (options.level) {
    const SkimLevel* s = level_of(*options.level);
    if (!s) return corrupt("no skim level " + std::to_string(*options.level));
    timeline_ = s->timeline;
    summary.level = *options.level;
  } else if (options.timeline) {
    timeline_ = *options.timeline;
    summary.level = kExplicitTimeline;
    for (std::size_t k = 0; k < timeline_.size(); ++k)
      if (!timeline_[k].valid() || timeline_[k].value() >= n ||
          (k > 0 && !(timeline_[k - 1] < timeline_[k])))
        return invalid_argument("timeline entry " + std::to_string(k) +
                                " is not an increasing frame below " + std::to_string(n));
  } else {
    // The cut list is not stored: it is recomputed from the stored level-1 set with the
    // default options (those the encoder uses), as the levels 2 and 3 stored are.
    T3DV_ASSIGN_OR_RETURN(SkimTables tables, tables_with_level1(src_.dict, level_of(1)->stored));
    T3DV_ASSIGN_OR_RETURN(SkimLevel s,
                          skim_for_target_ratio(src_.dict, tables, *options.target_ratio));
    timeline_ = std::move(s.timeline);
    summary.level = s.level;
  }
  if (timeline_.empty()) return corrupt("skim timeline without frames");
  out_of_.assign(n, kCut);
  for (std::uint32_t k = 0; k < timeline_.size(); ++k) out_of_[timeline_[k].value()] = k;
  return {};
}

Status Transcoder::load_keyframes() {
  const std::uint32_t nk = in_.keyframe_count();
  key_map_.assign(nk, kCut);
  vertices_.assign(nk, 0);
  triangles_.assign(nk, 0);
  bones_.assign(nk, 0);
  for (FrameIndex s : timeline_) key_map_[in_.frame(s).keyframe.value()] = 0;
  T3DV_RETURN_IF_ERROR(keep_base_chains());
  texture_map_.assign(in_.texture_count(), kCut);
  std::uint32_t next = 0;
  // Output numbers follow the source's order, so a base stays earlier than its derived ones.
  for (std::uint32_t k = 0; k < nk; ++k) {
    if (key_map_[k] == kCut) continue;
    key_map_[k] = next++;
    const std::string where = "keyframe " + std::to_string(k);
    if (base_[k] != kCut) {  // a derived keyframe has its root's mesh and bones
      vertices_[k] = vertices_[base_[k]];
      triangles_[k] = triangles_[base_[k]];
      bones_[k] = bones_[base_[k]];
      continue;
    }
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> kfrm, in_.read_keyframe(KeyframeIndex(k)));
    auto table = parse_keyframe_chunk(kfrm, in_.texture_count(), {}, reserved_);
    if (!table.ok()) return table.status().with_context(where + " (KFRM)");
    vertices_[k] = table->vertex_count;
    triangles_[k] = table->triangle_count;
    for (const SubmeshEntry& s : table->submeshes)
      if (s.texture != f::kNone) texture_map_[s.texture] = 0;
    const std::uint32_t skin_chunk = in_.skin_chunk(KeyframeIndex(k));
    if (skin_chunk == f::kNone) return corrupt(where + " has no SKIN chunk");
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skin, in_.read_chunk(skin_chunk));
    auto binding = parse_skin_chunk(skin, table->vertex_count);
    if (!binding.ok()) return binding.status().with_context(where + " (SKIN)");
    bones_[k] = std::uint32_t(binding->bone_count());
  }
  next = 0;
  for (auto& t : texture_map_)
    if (t != kCut) t = next++;
  return {};
}

Status Transcoder::keep_base_chains() {
  // A kept derived keyframe needs its whole chain (spec/t3dv-format-2.md §2, §4). Bases are
  // earlier keyframes, so one pass from the last keyframe down closes the set.
  base_.assign(key_map_.size(), kCut);
  for (std::uint32_t k = std::uint32_t(key_map_.size()); k-- > 0;) {
    if (key_map_[k] == kCut || !is_derived(k)) continue;
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> kdrv, in_.read_keyframe(KeyframeIndex(k)));
    const std::optional<std::uint32_t> base_of = derived_keyframe_base(kdrv);
    if (!base_of)
      return parse_error("keyframe " + std::to_string(k) +
                         " (KDRV): payload shorter than its prefix");
    const std::uint32_t base = *base_of;
    if (base >= k)
      return corrupt("keyframe " + std::to_string(k) + " (KDRV): base keyframe " +
                     std::to_string(base) + " is not an earlier keyframe");
    base_[k] = base;
    key_map_[base] = 0;
  }
  return {};
}

Result<TransformRecord> Transcoder::stored_record(std::uint32_t src) {
  const std::uint32_t key = in_.frame(FrameIndex(src)).keyframe.value();
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes,
                        in_.read_record(FrameIndex(src), f::kSlotTransforms));
  auto rec = parse_transform_record(bytes, bones_[key], reserved_);
  if (!rec.ok()) return rec.status().with_context(frame_at(src) + " (XFRM)");
  if (rec->kind != f::kTransformStored)
    return corrupt(frame_at(src) + " (XFRM) is an interpolation anchor but is interpolated");
  return rec;
}

Result<std::vector<std::uint8_t>> Transcoder::transform_record(std::uint32_t k, bool* stored,
                                                               bool* materialised) {
  const std::uint32_t src = timeline_[k].value();
  const FrameEntry entry = in_.frame(FrameIndex(src));
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes,
                        in_.read_record(FrameIndex(src), f::kSlotTransforms));
  if (bytes.empty()) return corrupt(frame_at(src) + " has no transform record");
  auto rec = parse_transform_record(bytes, bones_[entry.keyframe.value()], reserved_);
  if (!rec.ok()) return rec.status().with_context(frame_at(src) + " (XFRM)");
  *materialised = false;
  if (rec->kind == f::kTransformStored) {
    *stored = true;
    return newer_minor() ? encode_transform_record(*rec) : bytes;  // reserved bytes as zero
  }
  const std::uint32_t a = rec->from.value(), b = rec->to.value();
  if (!(a < src && src < b && b < in_.header().frame_count) ||
      in_.frame(FrameIndex(a)).keyframe != entry.keyframe ||
      in_.frame(FrameIndex(b)).keyframe != entry.keyframe)
    return corrupt(frame_at(src) + " (XFRM): bad interpolation anchors " + std::to_string(a) +
                   " and " + std::to_string(b));
  // Kept as interpolated only when nothing between the anchors was cut: then the output's
  // interpolation parameter float(k − a') / float(b' − a') is the source's.
  if (out_of_[a] != kCut && out_of_[b] != kCut && out_of_[b] - out_of_[a] == b - a) {
    *stored = false;
    rec->from = FrameIndex(out_of_[a]);
    rec->to = FrameIndex(out_of_[b]);
    return encode_transform_record(*rec);
  }
  // Materialise: spec/reconstruction.md §3 exactly as the decoder evaluates it, then quantised
  // on the earlier anchor's translation step.
  T3DV_ASSIGN_OR_RETURN(TransformRecord ra, stored_record(a));
  T3DV_ASSIGN_OR_RETURN(TransformRecord rb, stored_record(b));
  const std::vector<RigidTransform> ta = dequantize_transforms(ra), tb = dequantize_transforms(rb);
  std::vector<RigidTransform> out;
  interpolate_transforms(ta, tb, interpolation_parameter(src, a, b), out);
  auto q = quantize_transforms(out, ra.translation_step);
  if (!q.ok()) return q.status().with_context(frame_at(src) + " (XFRM, materialised)");
  *stored = true;
  *materialised = true;
  return encode_transform_record(*q);
}

Result<std::vector<std::uint8_t>> Transcoder::residual_record(std::uint32_t k,
                                                              FrameIndex* residual_intra,
                                                              bool* made_intra) {
  const std::uint32_t src = timeline_[k].value();
  const FrameEntry entry = in_.frame(FrameIndex(src));
  *residual_intra = FrameIndex::invalid();
  *made_intra = false;
  if (entry.records.size() <= f::kSlotResiduals || !entry.records[f::kSlotResiduals].present())
    return std::vector<std::uint8_t>{};
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes,
                        in_.read_record(FrameIndex(src), f::kSlotResiduals));
  auto rec = parse_residual_record(bytes, vertices_[entry.keyframe.value()],
                                   midpoint_bound(entry.keyframe.value()), reserved_);
  if (!rec.ok()) return rec.status().with_context(frame_at(src) + " (RESD)");
  if (rec->kind == f::kResidualIntra) {
    *residual_intra = FrameIndex(k);
    return newer_minor() ? encode_residual_record(*rec) : bytes;  // reserved bytes as zero
  }
  const std::uint32_t base = rec->base.value();
  if (!(base < src)) return corrupt(frame_at(src) + " (RESD): base frame does not precede it");
  if (out_of_[base] != kCut && new_intra_[out_of_[base]].valid()) {
    *residual_intra = new_intra_[out_of_[base]];
    if (newer_minor()) {
      rec->base = FrameIndex(out_of_[base]);
      return encode_residual_record(*rec);
    }
    byte_codec::store_u32(bytes.data() + 12, out_of_[base]);
    return bytes;
  }
  // The base was cut: the same integers, intra.
  ResidualRecord intra;
  intra.kind = f::kResidualIntra;
  const std::uint32_t key = entry.keyframe.value();
  T3DV_RETURN_IF_ERROR(
      decode_residual_chain(in_, FrameIndex(src), vertices_[key], midpoint_bound(key), decoded_));
  intra.values = decoded_.values;
  intra.step = decoded_.step;
  intra.subdivision = rec->subdivision;  // a frame's midpoints are its own (never predicted)
  intra.midpoint_step = rec->midpoint_step;
  intra.midpoints = std::move(rec->midpoints);
  *residual_intra = FrameIndex(k);
  *made_intra = true;
  return encode_residual_record(intra);
}

Result<Dictionary> Transcoder::output_dictionary() const {
  const Dictionary& s = src_.dict;
  Dictionary d;
  d.tau = s.tau;
  d.fps = s.fps;
  // Classes keep their ids, labels and leader descriptors (what defines them); a class with no
  // output frame (levels 1 and 2 keep every class; level 3 may drop classes under 0.5 s) is
  // dropped.
  std::vector<std::uint32_t> class_map(s.class_count(), kCut);
  for (FrameIndex t : timeline_) class_map[s.frame_class[t.value()].value()] = 0;
  std::uint32_t next = 0;
  for (std::uint32_t c = 0; c < s.class_count(); ++c) {
    if (class_map[c] == kCut) continue;
    class_map[c] = next++;
    d.classes.push_back(s.classes[c]);
    d.classes.back().leader = FrameIndex::invalid();
  }
  d.frame_class.resize(timeline_.size());
  for (std::uint32_t k = 0; k < timeline_.size(); ++k) {
    const std::uint32_t c = class_map[s.frame_class[timeline_[k].value()].value()];
    d.frame_class[k] = ClusterIndex(c);
    // The leader is the class's first frame: its first output frame.
    if (!d.classes[c].leader.valid()) d.classes[c].leader = FrameIndex(k);
  }
  T3DV_RETURN_IF_ERROR(rebuild_derived(d));
  return d;
}

std::vector<FrameIndex> Transcoder::output_level1() const {
  // A frame not stored at the source's level 1 stays dropped when both of its level-1 anchors
  // and every frame between them are on the output (its interpolation is then unchanged);
  // otherwise it is stored. The first and last frames of every output class run are stored
  // too (level 1's rule; for the skim levels they are source run ends anyway).
  const std::vector<ClusterIndex>& cls = src_.dict.frame_class;
  const std::vector<FrameIndex>* l1 = nullptr;
  for (const SkimLevel& s : src_skims_)
    if (s.level == 1) l1 = &s.stored;
  std::vector<FrameIndex> out;
  for (std::uint32_t k = 0; k < timeline_.size(); ++k) {
    const FrameIndex f = timeline_[k];
    auto it = std::lower_bound(l1->begin(), l1->end(), f);
    bool stored = it == l1->end() || *it == f || it == l1->begin() || k == 0 ||
                  k + 1 == timeline_.size() || cls[timeline_[k - 1].value()] != cls[f.value()] ||
                  cls[timeline_[k + 1].value()] != cls[f.value()];
    if (!stored) {
      const std::uint32_t a = (it - 1)->value(), b = it->value();
      stored = out_of_[a] == kCut || out_of_[b] == kCut || out_of_[b] - out_of_[a] != b - a;
    }
    if (stored) out.push_back(FrameIndex(k));
  }
  return out;
}

Status Transcoder::run(const std::string& output, const SkimTranscodeOptions& options,
                       SkimTranscodeSummary& summary) {
  T3DV_RETURN_IF_ERROR(choose_timeline(options, summary));
  T3DV_RETURN_IF_ERROR(load_keyframes());
  const std::uint32_t nout = std::uint32_t(timeline_.size());

  WriterOptions wo;
  wo.fps_num = in_.header().fps_num;
  wo.fps_den = in_.header().fps_den;
  wo.frame_count = nout;
  wo.faststart = (in_.header().flags & f::kFileFlagFaststart) != 0;
  // A file without derived keyframes is written as 1.0 (spec/t3dv-format-2.md §1).
  for (std::uint32_t k = 0; k < key_map_.size(); ++k)
    if (key_map_[k] != kCut && base_[k] != kCut) wo.version_major = f::kVersionMajorDerived;
  auto created = ContainerWriter::create(output, wo);
  if (!created.ok()) return created.status().with_context(output);
  ContainerWriter w = std::move(created).value();
  auto wrote = [&](Status s) { return s.ok() ? s : s.with_context(output); };

  for (std::uint32_t t = 0; t < texture_map_.size(); ++t) {
    if (texture_map_[t] == kCut) continue;
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> texr, in_.read_texture(t));
    // The one reserved field of TEXR (spec/t3dv-format.md §5), ignored in a newer minor's input.
    if (newer_minor() && texr.size() >= 16) std::fill(texr.begin() + 12, texr.begin() + 16, 0);
    T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkTexture, texr).status()));
  }
  bool textures_renumbered = false;
  for (std::uint32_t t = 0; t < texture_map_.size(); ++t)
    textures_renumbered |= texture_map_[t] != kCut && texture_map_[t] != t;
  for (std::uint32_t k = 0; k < key_map_.size(); ++k) {
    if (key_map_[k] == kCut) continue;
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> kfrm, in_.read_keyframe(KeyframeIndex(k)));
    if (base_[k] != kCut) {  // only the base's number changes
      byte_codec::store_u32(kfrm.data(), key_map_[base_[k]]);
      // The transform record's reserved bytes 1-3 (spec/t3dv-format-2.md §3.1, 1.0 §7.3).
      if (newer_minor() && kfrm.size() >= kDerivedPrefixBytes + 4)
        std::fill(kfrm.begin() + kDerivedPrefixBytes + 1, kfrm.begin() + kDerivedPrefixBytes + 4,
                  std::uint8_t(0));
      T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkDerivedKeyframe, kfrm).status()));
      continue;
    }
    if (textures_renumbered || newer_minor()) {
      // Only the submesh table changes (renumbered, reserved fields zero); the Draco
      // bitstreams are copied.
      auto table = parse_keyframe_chunk(kfrm, in_.texture_count(), {}, reserved_);
      if (!table.ok()) return table.status();
      for (SubmeshEntry& s : table->submeshes)
        if (s.texture != f::kNone) s.texture = texture_map_[s.texture];
      kfrm = encode_keyframe_chunk(*table);
    }
    T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkKeyframe, kfrm).status()));
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skin,
                          in_.read_chunk(in_.skin_chunk(KeyframeIndex(k))));
    T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkSkin, skin).status()));
  }

  T3DV_ASSIGN_OR_RETURN(StreamHandle xfrm, w.begin_stream(f::kChunkTransforms));
  T3DV_ASSIGN_OR_RETURN(StreamHandle resd, w.begin_stream(f::kChunkResiduals));
  new_intra_.assign(nout, FrameIndex::invalid());
  summary.materialised.assign(nout, false);
  for (std::uint32_t k = 0; k < nout; ++k) {
    const FrameEntry entry = in_.frame(timeline_[k]);
    FrameRecordSpec spec;
    spec.keyframe = KeyframeIndex(key_map_[entry.keyframe.value()]);
    spec.flags = entry.flags;
    spec.records.resize(f::kRecordSlots);
    bool stored = false, materialised = false;
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> xr,
                          transform_record(k, &stored, &materialised));
    T3DV_ASSIGN_OR_RETURN(spec.records[f::kSlotTransforms], w.append_record(xfrm, xr));
    summary.stored_frames += stored;
    summary.materialised_frames += materialised;
    summary.materialised[k] = materialised;
    FrameIndex intra;
    bool made_intra = false;
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> rr, residual_record(k, &intra, &made_intra));
    summary.residuals_made_intra += made_intra;
    if (!rr.empty()) {
      T3DV_ASSIGN_OR_RETURN(spec.records[f::kSlotResiduals], w.append_record(resd, rr));
    }
    new_intra_[k] = intra;
    spec.residual_intra = intra;
    T3DV_RETURN_IF_ERROR(wrote(w.add_frame(spec)));
  }
  T3DV_RETURN_IF_ERROR(wrote(w.end_stream(xfrm)));
  T3DV_RETURN_IF_ERROR(wrote(w.end_stream(resd)));

  T3DV_ASSIGN_OR_RETURN(Dictionary dict, output_dictionary());
  T3DV_ASSIGN_OR_RETURN(SkimTables tables, tables_with_level1(dict, output_level1()));
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> dict_bytes, encode_dictionary_chunk(dict));
  T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkDictionary, dict_bytes).status()));
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skim_bytes, encode_skim_chunk(tables.levels));
  T3DV_RETURN_IF_ERROR(wrote(w.add_chunk(f::kChunkSkim, skim_bytes).status()));
  T3DV_RETURN_IF_ERROR(wrote(w.finish()));

  summary.frames_in = in_.header().frame_count;
  summary.frames_out = nout;
  summary.ratio = double(summary.frames_in) / double(nout);
  summary.keyframes_in = in_.keyframe_count();
  summary.textures_in = in_.texture_count();
  for (std::uint32_t k : key_map_) summary.keyframes_out += k != kCut;
  for (std::uint32_t t : texture_map_) summary.textures_out += t != kCut;
  summary.bytes_in = in_.file_bytes();
  std::error_code ec;
  summary.bytes_out = std::filesystem::file_size(output, ec);
  summary.timeline = timeline_;
  return {};
}

}  // namespace

Result<SkimTranscodeSummary> skim_transcode(const std::string& input, const std::string& output,
                                            const SkimTranscodeOptions& options) {
  T3DV_RETURN_IF_ERROR(check_options(input, output, options));
  T3DV_ASSIGN_OR_RETURN(ContainerReader in, ContainerReader::open(input, options.limits));
  SkimTranscodeSummary summary;
  Transcoder t(in, input);
  const Status s = t.run(output, options, summary);
  // On failure the writer (destroyed unfinished) has removed its temporary file: nothing exists
  // under `output`. Errors of the output name it; the others concern the input.
  if (!s.ok())
    return s.message().find(output) != std::string::npos ||
                   s.message().find(input) != std::string::npos
               ? s
               : s.with_context(input);
  return summary;
}

}  // namespace t3dv
