// Decoder: keyframe cache, transform records (stored / interpolated), skinning, residual chains.
// The order of operations is normative (spec/reconstruction.md); the comments name the section.
#include "t3dv/decoder.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <list>
#include <mutex>
#include <thread>

#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/internal/derived_keyframe.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/residual.h"
#include "t3dv/internal/residual_chain.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/internal/subdivision.h"

namespace t3dv {

namespace f = format;

namespace {

/// A decoded keyframe: canonical vertices and connectivity, its skin binding and weld classes.
struct Keyframe {
  KeyframeIndex index;
  std::uint32_t derivation_depth = 0;  // links back to the coded root (format 2.0 §7)
  std::vector<Vec3f> rest;
  std::vector<Vec2f> uvs;
  std::vector<Triangle> triangles;
  std::vector<DecodedSubmesh> submeshes;
  SkinBinding skin;
  // The per-frame layouts of the binding and the weld classes (skinning.h, residual.h).
  SkinPlan skin_plan;
  NormalPlan normal_plan;
  std::vector<std::uint32_t> weld;  // weld classes of rest (kept for the subdivision)
  std::uint64_t bytes = 0;
  // Built on the first subdivided frame of this keyframe (spec/reconstruction.md §4.1).
  mutable std::shared_ptr<const SubdivisionTopology> subdivision;
};

std::string frame_at(FrameIndex i) {
  return "frame " + std::to_string(i.value());
}

/// The checks open() makes after the container's (profile, keyframes, SKIN count).
Status check_opened(const ContainerReader& c, const std::string& name);

}  // namespace

struct Decoder::Impl {
  ContainerReader reader;
  DecoderOptions options;
  std::uint64_t cache_budget = 0;
  // The cache and its counters are shared with the prefetch worker: `mutex` guards `cache`,
  // `stats`, `loading` and `queue`.
  std::mutex mutex;
  std::list<std::shared_ptr<const Keyframe>> cache;  // most recently used first
  Stats stats;
  // Prefetch worker (DecoderOptions::prefetch_frames): loads queued keyframes in the background.
  std::thread worker;
  std::condition_variable wake;  // the worker: work queued or stopping
  std::condition_variable done;  // decode: the keyframe in `loading` is in the cache (or failed)
  std::deque<KeyframeIndex> queue;
  KeyframeIndex loading;  // the keyframe the worker is decoding now, if any
  bool stopping = false;
  // Push stream: the frames found ready (readiness never goes back), the file-level failure.
  std::vector<bool> ready_frames;
  Status stream_status;
  KeyframeIndex last_keyframe;
  // The last decoded residual (reused when the next frame predicts from it) with the frame's
  // own subdivision block.
  DecodedResidual residual;
  // Scratch, reused.
  std::vector<RigidTransform> transforms, anchor_a, anchor_b;
  std::vector<BoneMatrix> matrices;
  std::vector<Vec3fPadded> positions;  // skinned (then displaced) positions
  NormalScratch normals;
  std::vector<Vec3f> residual_normals;  // per vertex, for the subdivision's midpoints
  std::vector<Vec3f> unsubdivided;      // the displaced keyframe vertices of a subdivided frame

  explicit Impl(ContainerReader r) : reader(std::move(r)) {}
  ~Impl() { stop_worker(); }

  Result<std::shared_ptr<const Keyframe>> keyframe(KeyframeIndex k);
  /// The cached keyframe k (made most recently used), or null. Precondition: mutex held.
  std::shared_ptr<const Keyframe> cached(KeyframeIndex k);
  /// Adds a loaded keyframe: at the front when it is the one in use, else second (prefetched:
  /// the keyframe in use stays first). Precondition: mutex held.
  void insert(std::shared_ptr<const Keyframe> kf, bool in_use);
  void start_worker();
  void stop_worker();
  void worker_loop();
  /// Queues the keyframes of the next prefetch_frames frames after i that are not cached.
  void queue_prefetch(FrameIndex i);
  /// Ok when every chunk frame i's decode reads has arrived (a push stream); kNeedMoreInput
  /// before; the error of a damaged chunk or record it needs.
  Status dependencies_ready(FrameIndex i) const;
  /// A push stream's index has arrived: the checks open() makes, and the readiness table.
  Status stream_opened() {
    T3DV_RETURN_IF_ERROR(check_opened(reader, stream_name));
    ready_frames.assign(reader.header().frame_count, false);
    return {};
  }
  std::string stream_name;
  Status keyframe_ready(KeyframeIndex k) const;
  /// Keyframe k decoded from its chunks; `depth` derived keyframes above it are being loaded
  /// (a base is loaded, and cached, on the way to its derived keyframe).
  Result<std::shared_ptr<const Keyframe>> load_keyframe(KeyframeIndex k, std::uint32_t depth = 0);
  Result<std::shared_ptr<const Keyframe>> load_derived_keyframe(
      KeyframeIndex k, std::span<const std::uint8_t> payload, std::uint32_t depth);
  /// The per-frame plans, weld classes and byte count of a keyframe whose rest, triangles and
  /// binding are set.
  static std::shared_ptr<const Keyframe> finish_keyframe(std::shared_ptr<Keyframe> kf);
  Status transforms_of(FrameIndex i, const Keyframe& kf, std::vector<RigidTransform>& out,
                       bool* interpolated);
  Status stored_transforms(FrameIndex i, const Keyframe& kf, std::vector<RigidTransform>& out);
  Status residual_of(FrameIndex i, const Keyframe& kf, bool* present);
  Result<const SubdivisionTopology*> subdivision_of(const Keyframe& kf);
  /// Drops least recently used keyframes (never the front) while over the budget; a
  /// keyframe's bytes include its subdivision topology once built.
  void evict_over_budget();
};

Result<const SubdivisionTopology*> Decoder::Impl::subdivision_of(const Keyframe& kf) {
  if (!kf.subdivision) {
    auto t = std::make_shared<SubdivisionTopology>(subdivision_topology(kf.triangles, kf.weld));
    if (t->vertex_count() > options.limits.max_vertices_per_keyframe)
      return limit_exceeded("keyframe " + std::to_string(kf.index.value()) + ": subdivided to " +
                            std::to_string(t->vertex_count()) + " vertices, the limit is " +
                            std::to_string(options.limits.max_vertices_per_keyframe));
    const std::lock_guard<std::mutex> lock(mutex);
    kf.subdivision = std::move(t);
    stats.cache_bytes += kf.subdivision->bytes();
    evict_over_budget();  // kf is the cache's front (just used): never evicted here
  }
  return kf.subdivision.get();
}

Result<std::shared_ptr<const Keyframe>> Decoder::Impl::load_derived_keyframe(
    KeyframeIndex k, std::span<const std::uint8_t> payload, std::uint32_t depth) {
  const std::string where = "keyframe " + std::to_string(k.value()) + " (KDRV)";
  const std::optional<std::uint32_t> base_of = derived_keyframe_base(payload);
  if (!base_of) return parse_error(where + ": payload shorter than its prefix");
  const std::uint32_t base = *base_of;
  if (base >= k.value())
    return corrupt(where + ": base keyframe " + std::to_string(base) +
                   " is not an earlier keyframe");
  const auto too_deep = [&] {
    return limit_exceeded(where + ": more than " +
                          std::to_string(f::BaselineProfile::max_derivation_depth) +
                          " derived keyframes back to a coded one");
  };
  // `depth` bounds the recursion; the chain's own depth (below) is the rule, whatever the cache.
  if (depth >= f::BaselineProfile::max_derivation_depth) return too_deep();
  std::shared_ptr<const Keyframe> b;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    b = cached(KeyframeIndex(base));
  }
  if (!b) {
    auto loaded = load_keyframe(KeyframeIndex(base), depth + 1);
    // The keyframe asked for names the chain; the link that failed says what is wrong.
    if (!loaded.ok()) return depth == 0 ? loaded.status().with_context(where) : loaded.status();
    b = std::move(loaded).value();
    const std::lock_guard<std::mutex> lock(mutex);
    if (!cached(KeyframeIndex(base))) insert(b, false);  // the next keyframe of a chain needs it
  }
  if (b->derivation_depth >= f::BaselineProfile::max_derivation_depth) return too_deep();
  auto record = parse_derived_keyframe(payload, std::uint32_t(b->rest.size()),
                                       std::uint32_t(b->skin.bone_count()), b->triangles,
                                       f::reserved_rule(reader.header().version_minor));
  if (!record.ok()) return record.status().with_context(where);
  auto kf = std::make_shared<Keyframe>();
  kf->index = k;
  kf->derivation_depth = b->derivation_depth + 1;
  kf->uvs = b->uvs;
  kf->triangles = b->triangles;
  kf->submeshes = b->submeshes;
  kf->skin = b->skin;
  kf->skin.bone_pivots = record->pivots;
  kf->rest.resize(b->rest.size());
  derived_rest(b->rest, b->skin, *record, kf->rest);
  return finish_keyframe(std::move(kf));
}

std::shared_ptr<const Keyframe> Decoder::Impl::finish_keyframe(std::shared_ptr<Keyframe> kf) {
  kf->skin_plan = make_skin_plan(kf->rest, kf->skin);
  kf->weld = weld_classes(kf->rest);
  kf->normal_plan = make_normal_plan(kf->triangles, kf->weld);
  kf->bytes = kf->rest.size() * (sizeof(Vec3f) + sizeof(Vec2f) + 16 + sizeof(std::uint32_t)) +
              kf->triangles.size() * sizeof(Triangle) + kf->skin.bone_count() * 12 +
              kf->skin_plan.bytes() + kf->normal_plan.bytes();
  return std::shared_ptr<const Keyframe>(std::move(kf));
}

Result<std::shared_ptr<const Keyframe>> Decoder::Impl::load_keyframe(KeyframeIndex k,
                                                                     std::uint32_t depth) {
  const std::string where = "keyframe " + std::to_string(k.value());
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> payload, reader.read_keyframe(k));
  if (reader.chunks()[reader.keyframe_chunk(k)].type == f::kChunkDerivedKeyframe)
    return load_derived_keyframe(k, payload, depth);
  auto parsed = parse_keyframe_chunk(payload, reader.texture_count(), options.limits,
                                     format::reserved_rule(reader.header().version_minor));
  if (!parsed.ok()) return parsed.status().with_context(where + " (KFRM)");
  auto kf = std::make_shared<Keyframe>();
  kf->index = k;
  KeyframeLimits klimits;
  klimits.max_vertices = options.limits.max_vertices_per_keyframe;
  klimits.max_triangles = 2 * options.limits.max_vertices_per_keyframe;
  klimits.material_count = 1;  // one material per submesh bitstream (§7.1)
  bool uvs = false;
  for (std::size_t j = 0; j < parsed->submeshes.size(); ++j) {
    const SubmeshEntry& e = parsed->submeshes[j];
    const std::string sub = where + " submesh " + std::to_string(j);
    auto mesh = decode_keyframe_mesh(e.draco, klimits);
    if (!mesh.ok()) return mesh.status().with_context(sub);
    if (mesh->vertex_count() != e.vertex_count || mesh->triangle_count() != e.triangle_count)
      return corrupt(sub + ": Draco decoded " + std::to_string(mesh->vertex_count()) +
                     " vertices and " + std::to_string(mesh->triangle_count()) +
                     " triangles, the table says " + std::to_string(e.vertex_count) + " and " +
                     std::to_string(e.triangle_count));
    if (j == 0) uvs = mesh->has_uvs();
    if (mesh->has_uvs() != uvs)
      return corrupt(sub + ": texture coordinates present in some submeshes only");
    const std::uint32_t base = std::uint32_t(kf->rest.size());
    DecodedSubmesh s;
    s.first_triangle = std::uint32_t(kf->triangles.size());
    s.triangle_count = e.triangle_count;
    s.texture = e.texture;
    s.diffuse = Vec3f(e.diffuse[0], e.diffuse[1], e.diffuse[2]);
    kf->submeshes.push_back(s);
    kf->rest.insert(kf->rest.end(), mesh->positions.begin(), mesh->positions.end());
    if (uvs) kf->uvs.insert(kf->uvs.end(), mesh->uvs.begin(), mesh->uvs.end());
    for (const Triangle& t : mesh->triangles)
      kf->triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  const std::uint32_t skin_chunk = reader.skin_chunk(k);
  if (skin_chunk == f::kNone) return corrupt(where + " has no SKIN chunk");
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skin_bytes, reader.read_chunk(skin_chunk));
  auto skin = parse_skin_chunk(skin_bytes, std::uint32_t(kf->rest.size()), options.limits);
  if (!skin.ok()) return skin.status().with_context(where + " (SKIN)");
  kf->skin = std::move(skin).value();
  return finish_keyframe(std::move(kf));
}

std::shared_ptr<const Keyframe> Decoder::Impl::cached(KeyframeIndex k) {
  for (auto it = cache.begin(); it != cache.end(); ++it) {
    if ((*it)->index == k) {
      cache.splice(cache.begin(), cache, it);
      return cache.front();
    }
  }
  return nullptr;
}

void Decoder::Impl::insert(std::shared_ptr<const Keyframe> kf, bool in_use) {
  ++stats.keyframe_loads;
  stats.cache_bytes += kf->bytes;
  cache.insert(in_use || cache.empty() ? cache.begin() : std::next(cache.begin()), std::move(kf));
  evict_over_budget();
}

Result<std::shared_ptr<const Keyframe>> Decoder::Impl::keyframe(KeyframeIndex k) {
  {
    std::unique_lock<std::mutex> lock(mutex);
    // A keyframe the worker is decoding now is waited for, not decoded twice.
    done.wait(lock, [&] { return loading != k; });
    if (auto kf = cached(k)) return kf;
  }
  T3DV_ASSIGN_OR_RETURN(std::shared_ptr<const Keyframe> kf, load_keyframe(k));
  const std::lock_guard<std::mutex> lock(mutex);
  insert(kf, true);
  return kf;
}

void Decoder::Impl::evict_over_budget() {
  // Never the first two: the keyframe in use and the one prefetched after it.
  while (cache.size() > 2 && stats.cache_bytes > cache_budget) {
    const Keyframe& last = *cache.back();
    stats.cache_bytes -= last.bytes + (last.subdivision ? last.subdivision->bytes() : 0);
    cache.pop_back();
  }
}

void Decoder::Impl::start_worker() {
#if !defined(__EMSCRIPTEN__) || defined(__EMSCRIPTEN_PTHREADS__)
  if (options.prefetch_frames == 0) return;
  try {
    worker = std::thread([this] { worker_loop(); });
  } catch (const std::system_error&) {
    // No thread: prefetch() still works on the caller's thread.
  }
#endif
}

void Decoder::Impl::stop_worker() {
  if (!worker.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    stopping = true;
  }
  wake.notify_all();
  worker.join();
}

void Decoder::Impl::worker_loop() {
  std::unique_lock<std::mutex> lock(mutex);
  while (true) {
    wake.wait(lock, [&] { return stopping || !queue.empty(); });
    if (stopping) return;
    const KeyframeIndex k = queue.front();
    queue.pop_front();
    bool present = false;
    for (const auto& kf : cache) present |= kf->index == k;
    if (present) continue;
    loading = k;
    lock.unlock();
    auto kf = load_keyframe(k);  // a failure is reported when the frame itself is decoded
    lock.lock();
    if (kf.ok()) insert(std::move(kf).value(), false);
    loading = KeyframeIndex::invalid();
    done.notify_all();
  }
}

void Decoder::Impl::queue_prefetch(FrameIndex i) {
  if (!worker.joinable()) return;
  // A few keyframes ahead, in timeline order, keep the worker busy through runs of short
  // keyframe spans (fast motion switches keyframe every frame or two).
  constexpr std::size_t kDepth = 4;
  const std::uint32_t n = reader.header().frame_count;
  const std::uint32_t end = std::uint32_t(
      std::min<std::uint64_t>(n, std::uint64_t(i.value()) + 1 + options.prefetch_frames));
  const KeyframeIndex current = reader.frame(i).keyframe;
  bool queued = false;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (std::uint32_t j = i.value() + 1; j < end && queue.size() < kDepth; ++j) {
      const KeyframeIndex k = reader.frame(FrameIndex(j)).keyframe;
      if (k == current || k == loading) continue;
      if (std::find(queue.begin(), queue.end(), k) != queue.end()) continue;
      bool present = false;
      for (const auto& kf : cache) present |= kf->index == k;
      if (present || !keyframe_ready(k).ok()) continue;
      queue.push_back(k);
      queued = true;
    }
  }
  if (queued) wake.notify_one();
}

Status Decoder::Impl::keyframe_ready(KeyframeIndex k) const {
  // A derived keyframe is ready when its KDRV and its base chain are (format 2.0): bases are
  // earlier keyframes, so the walk ends; its depth is bounded by the profile.
  for (std::uint32_t depth = 0;; ++depth) {
    const std::uint32_t chunk = reader.keyframe_chunk(k);
    T3DV_RETURN_IF_ERROR(reader.chunk_ready(chunk));
    if (reader.chunks()[chunk].type != f::kChunkDerivedKeyframe)
      return reader.chunk_ready(reader.skin_chunk(k));
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, reader.read_chunk(chunk));
    const std::optional<std::uint32_t> base_of = derived_keyframe_base(bytes);
    if (!base_of)
      return parse_error("keyframe " + std::to_string(k.value()) +
                         " (KDRV): payload shorter than its prefix");
    const std::uint32_t base = *base_of;
    if (base >= k.value())
      return corrupt("keyframe " + std::to_string(k.value()) + " (KDRV): base keyframe " +
                     std::to_string(base) + " is not an earlier keyframe");
    if (depth >= f::BaselineProfile::max_derivation_depth)
      return limit_exceeded("keyframe " + std::to_string(k.value()) +
                            " (KDRV): chain deeper "
                            "than " +
                            std::to_string(f::BaselineProfile::max_derivation_depth));
    k = KeyframeIndex(base);
  }
}

// What decode(i) reads (spec/t3dv-format.md §6.4): its keyframe's KFRM and SKIN, its transform
// record and, when interpolated, its anchors' records, and its residual chain back to the intra
// record. The links come from the records' fixed prefixes; anything else wrong with a record is
// left to the decode, which reports it.
Status Decoder::Impl::dependencies_ready(FrameIndex i) const {
  const std::uint32_t n = reader.header().frame_count;
  const FrameEntry entry = reader.frame(i);
  T3DV_RETURN_IF_ERROR(keyframe_ready(entry.keyframe));
  auto record_ready = [&](FrameIndex j, std::uint32_t slot) -> Result<std::vector<std::uint8_t>> {
    const RecordRef& r = reader.frame(j).records[slot];
    if (!r.present()) return std::vector<std::uint8_t>{};
    return reader.read_record(j, slot);
  };
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> xfrm, record_ready(i, f::kSlotTransforms));
  const auto [from, to] = interpolation_anchors(xfrm);
  if (from.valid() && from.value() < n) T3DV_RETURN_IF_ERROR(record_ready(from, 0).status());
  if (to.valid() && to.value() < n) T3DV_RETURN_IF_ERROR(record_ready(to, 0).status());
  FrameIndex at = i;
  while (true) {
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> resd, record_ready(at, f::kSlotResiduals));
    const FrameIndex base = residual_base(resd);
    if (!base.valid() || !(base < at)) return {};
    at = base;
  }
}

Status Decoder::Impl::stored_transforms(FrameIndex i, const Keyframe& kf,
                                        std::vector<RigidTransform>& out) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, reader.read_record(i, f::kSlotTransforms));
  if (bytes.empty()) return corrupt(frame_at(i) + " has no transform record");
  auto rec = parse_transform_record(bytes, std::uint32_t(kf.skin.bone_count()),
                                    format::reserved_rule(reader.header().version_minor));
  if (!rec.ok()) return rec.status().with_context(frame_at(i) + " (XFRM)");
  if (rec->kind != f::kTransformStored)
    return corrupt(frame_at(i) + " is an interpolation anchor but is itself interpolated");
  dequantize_transforms(*rec, out);
  return {};
}

// spec/reconstruction.md §3: an interpolated frame between stored frames a < i < b of the same
// keyframe; t = float(i − a) / float(b − a); slerp of rotations, lerp of translations.
Status Decoder::Impl::transforms_of(FrameIndex i, const Keyframe& kf,
                                    std::vector<RigidTransform>& out, bool* interpolated) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, reader.read_record(i, f::kSlotTransforms));
  if (bytes.empty()) return corrupt(frame_at(i) + " has no transform record");
  auto rec = parse_transform_record(bytes, std::uint32_t(kf.skin.bone_count()),
                                    format::reserved_rule(reader.header().version_minor));
  if (!rec.ok()) return rec.status().with_context(frame_at(i) + " (XFRM)");
  if (rec->kind == f::kTransformStored) {
    *interpolated = false;
    dequantize_transforms(*rec, out);
    return {};
  }
  *interpolated = true;
  const FrameIndex a = rec->from, b = rec->to;
  if (!(a < i) || !(i < b) || b.value() >= reader.header().frame_count)
    return corrupt(frame_at(i) + " (XFRM): interpolation anchors " + std::to_string(a.value()) +
                   " and " + std::to_string(b.value()) + " do not enclose it");
  if (reader.frame(a).keyframe != kf.index || reader.frame(b).keyframe != kf.index)
    return corrupt(frame_at(i) + " (XFRM): an interpolation anchor uses another keyframe");
  T3DV_RETURN_IF_ERROR(stored_transforms(a, kf, anchor_a));
  T3DV_RETURN_IF_ERROR(stored_transforms(b, kf, anchor_b));
  interpolate_transforms(anchor_a, anchor_b,
                         interpolation_parameter(i.value(), a.value(), b.value()), out);
  return {};
}

// spec/reconstruction.md §4 (residual_chain.cpp), for frame i of keyframe kf.
Status Decoder::Impl::residual_of(FrameIndex i, const Keyframe& kf, bool* present) {
  const FrameEntry entry = reader.frame(i);
  *present = entry.records.size() > f::kSlotResiduals && entry.records[f::kSlotResiduals].present();
  if (!*present) return {};
  return decode_residual_chain(reader, i, std::uint32_t(kf.rest.size()),
                               residual_midpoint_bound(kf.triangles.size()), residual);
}

Decoder::Decoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Decoder::Decoder(Decoder&&) noexcept = default;
Decoder& Decoder::operator=(Decoder&&) noexcept = default;
Decoder::~Decoder() = default;

Decoder Decoder::from_reader(ContainerReader r, const DecoderOptions& options) {
  auto impl = std::make_unique<Impl>(std::move(r));
  impl->options = options;
  impl->cache_budget = std::min(options.cache_bytes, options.limits.max_keyframe_cache_bytes);
  impl->start_worker();
  return Decoder(std::move(impl));
}

namespace {
Status check_opened(const ContainerReader& c, const std::string& name) {
  if (c.header().profile != f::kProfileBaseline)
    return unsupported(name + ": profile " + std::to_string(c.header().profile));
  if (c.keyframe_count() == 0 && c.header().frame_count > 0)
    return corrupt(name + ": frames but no keyframe (KFRM) chunk");
  // One SKIN per coded keyframe (KFRM); a derived keyframe (KDRV, format 2.0) has none.
  const std::uint32_t coded = c.count_chunks(f::kChunkKeyframe);
  if (c.count_chunks(f::kChunkSkin) != coded)
    return corrupt(name + ": " + std::to_string(c.count_chunks(f::kChunkSkin)) +
                   " SKIN chunks for " + std::to_string(coded) + " coded keyframes (KFRM)");
  return {};
}
}  // namespace

Result<Decoder> Decoder::open(const std::string& path, const DecoderOptions& options) {
  T3DV_ASSIGN_OR_RETURN(ContainerReader r, ContainerReader::open(path, options.limits));
  T3DV_RETURN_IF_ERROR(check_opened(r, path));
  return from_reader(std::move(r), options);
}

Result<Decoder> Decoder::open(std::span<const std::uint8_t> bytes, const DecoderOptions& options,
                              const std::string& name) {
  T3DV_ASSIGN_OR_RETURN(ContainerReader r, ContainerReader::open(bytes, options.limits, name));
  T3DV_RETURN_IF_ERROR(check_opened(r, name));
  return from_reader(std::move(r), options);
}

Result<Decoder> Decoder::open(std::unique_ptr<RandomAccessInput> input,
                              const DecoderOptions& options, const std::string& name) {
  T3DV_ASSIGN_OR_RETURN(ContainerReader r,
                        ContainerReader::open(std::move(input), options.limits, name));
  T3DV_RETURN_IF_ERROR(check_opened(r, name));
  return from_reader(std::move(r), options);
}

Decoder Decoder::open_stream(const DecoderOptions& options, const std::string& name) {
  Decoder d = from_reader(ContainerReader::stream(options.limits, name), options);
  d.impl_->stream_name = name;
  return d;
}

Status Decoder::push(std::span<const std::uint8_t> bytes) {
  Impl& m = *impl_;
  if (!m.stream_status.ok()) return m.stream_status;
  const bool was_opened = m.reader.opened();
  Status s = m.reader.push(bytes);
  if (s.ok() && !was_opened && m.reader.opened()) s = m.stream_opened();
  if (!s.ok()) m.stream_status = s;
  return s;
}

Status Decoder::end_of_input() {
  Impl& m = *impl_;
  if (!m.stream_status.ok()) return m.stream_status;
  const bool was_opened = m.reader.opened();
  Status s = m.reader.end_of_input();
  if (s.ok() && !was_opened && m.reader.opened()) s = m.stream_opened();
  if (!s.ok()) m.stream_status = s;
  return s;
}

bool Decoder::opened() const {
  return impl_->reader.opened() && impl_->stream_status.ok();
}

Status Decoder::ready(FrameIndex i) {
  Impl& m = *impl_;
  if (!m.stream_status.ok()) return m.stream_status;
  if (!m.reader.opened())
    return {StatusCode::kNeedMoreInput, m.stream_name + ": the index has not arrived yet"};
  if (!i.valid() || i.value() >= frame_count())
    return invalid_argument("frame " + std::to_string(i.value()) + " of " +
                            std::to_string(frame_count()));
  if (m.reader.complete() || m.ready_frames[i.value()]) return {};
  T3DV_RETURN_IF_ERROR(m.dependencies_ready(i));
  m.ready_frames[i.value()] = true;
  return {};
}

Result<std::uint32_t> Decoder::prefetch(FrameIndex first, std::uint32_t count) {
  Impl& m = *impl_;
  if (!opened()) return std::uint32_t(0);
  std::uint32_t loaded = 0;
  const std::uint64_t end =
      std::min<std::uint64_t>(frame_count(), std::uint64_t(first.value()) + count);
  for (std::uint64_t j = first.value(); j < end; ++j) {
    const KeyframeIndex k = m.reader.frame(FrameIndex(std::uint32_t(j))).keyframe;
    {
      const std::lock_guard<std::mutex> lock(m.mutex);
      bool present = k == m.loading;
      for (const auto& kf : m.cache) present |= kf->index == k;
      if (present) continue;
      // Within the budget: stop when the cache is full (the keyframes already held are needed
      // sooner, or were used more recently).
      if (m.stats.cache_bytes >= m.cache_budget && !m.cache.empty()) break;
    }
    if (!m.keyframe_ready(k).ok()) continue;
    T3DV_ASSIGN_OR_RETURN(std::shared_ptr<const Keyframe> kf, m.load_keyframe(k));
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.insert(std::move(kf), false);
    ++loaded;
  }
  return loaded;
}

const ContainerReader& Decoder::container() const {
  return impl_->reader;
}
const FileHeader& Decoder::header() const {
  return impl_->reader.header();
}
std::uint32_t Decoder::frame_count() const {
  return impl_->reader.header().frame_count;
}
double Decoder::fps() const {
  return impl_->reader.header().fps();
}
std::uint32_t Decoder::keyframe_count() const {
  return impl_->reader.keyframe_count();
}
std::uint32_t Decoder::texture_count() const {
  return impl_->reader.texture_count();
}
Decoder::Stats Decoder::stats() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

Result<EmbeddedTexture> Decoder::texture(std::uint32_t t) const {
  if (t >= texture_count())
    return invalid_argument("texture " + std::to_string(t) + " of " +
                            std::to_string(texture_count()));
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> payload, impl_->reader.read_texture(t));
  auto parsed = parse_texture_chunk(payload, impl_->options.limits,
                                    format::reserved_rule(impl_->reader.header().version_minor));
  if (!parsed.ok()) return parsed.status().with_context("texture " + std::to_string(t));
  EmbeddedTexture e;
  e.format = parsed->format;
  e.width = parsed->width;
  e.height = parsed->height;
  e.bytes.assign(parsed->image.begin(), parsed->image.end());
  return e;
}

namespace {
// spec/reconstruction.md §4.1: the displaced keyframe subdivided once; output normals are the
// §4 normals of the subdivided mesh with its weld classes.
void decode_subdivided(const Keyframe& kf, const SubdivisionTopology& st,
                       std::span<const Vec3f> residual_normals,
                       std::span<const std::int32_t> midpoints, float midpoint_step,
                       std::vector<Vec3f>& unsubdivided, DecodedFrame& out, bool normals,
                       bool same_topology) {
  const std::uint32_t nv = st.vertex_count();
  unsubdivided.swap(out.positions);  // no copy; both buffers are reused frame to frame
  out.positions.resize(nv);
  subdivide_positions(st, unsubdivided, residual_normals, midpoints, midpoint_step, out.positions);
  if (normals) {
    out.normals.resize(nv);
    weld_normals(out.positions, st.triangles, st.weld_topology, out.normals);
  } else {
    out.normals.clear();
  }
  if (!same_topology || !out.subdivided) {
    if (kf.uvs.empty())
      out.uvs.clear();
    else
      subdivide_uvs(st, kf.uvs, out.uvs);
    out.triangles = st.triangles;
    out.submeshes = kf.submeshes;
    for (DecodedSubmesh& s : out.submeshes) {
      s.first_triangle *= 4;
      s.triangle_count *= 4;
    }
    internal::DecoderAccess::topology_owner(out) = &kf;
    out.subdivided = true;
  }
}
}  // namespace

Status Decoder::decode(FrameIndex i, DecodedFrame& out, bool normals) {
  Impl& m = *impl_;
  if (!m.reader.complete()) T3DV_RETURN_IF_ERROR(ready(i));
  if (!i.valid() || i.value() >= frame_count())
    return invalid_argument("frame " + std::to_string(i.value()) + " of " +
                            std::to_string(frame_count()));
  const FrameEntry entry = m.reader.frame(i);
  // Queued before this frame's own work, so that the worker decodes the next keyframes while
  // this thread decodes (or skins) this one.
  m.queue_prefetch(i);
  T3DV_ASSIGN_OR_RETURN(std::shared_ptr<const Keyframe> kf, m.keyframe(entry.keyframe));
  if (m.last_keyframe != entry.keyframe) {
    const std::lock_guard<std::mutex> lock(m.mutex);
    ++m.stats.keyframe_switches;
  }
  m.last_keyframe = entry.keyframe;

  bool interpolated = false;
  T3DV_RETURN_IF_ERROR(m.transforms_of(i, *kf, m.transforms, &interpolated));
  m.matrices.resize(m.transforms.size());
  for (std::size_t n = 0; n < m.transforms.size(); ++n)
    m.matrices[n] = bone_matrix(m.transforms[n], kf->skin.bone_pivots[n]);

  const std::size_t nv = kf->rest.size();
  const bool same_topology =
      internal::DecoderAccess::topology_owner(out) == kf.get() && out.keyframe == entry.keyframe;
  out.positions.resize(nv);
  m.positions.resize(nv);
  // spec/reconstruction.md §2 and §4, in the padded layout: the same operations per vertex.
  skin_positions(kf->skin_plan, kf->rest, kf->skin, m.matrices, m.positions);

  bool residual = false;
  T3DV_RETURN_IF_ERROR(m.residual_of(i, *kf, &residual));
  if (residual) {
    weld_normals(m.positions, kf->triangles, kf->normal_plan, m.normals);
    apply_residual(m.positions, kf->normal_plan, m.normals, m.residual.values, m.residual.step,
                   out.positions);
  } else {
    unpad_positions(m.positions, out.positions);
  }
  if (residual && m.residual.subdivision == 1) {
    T3DV_ASSIGN_OR_RETURN(const SubdivisionTopology* st, m.subdivision_of(*kf));
    if (m.residual.midpoints.size() != st->midpoint_count())
      return corrupt(frame_at(i) + " (RESD): " + std::to_string(m.residual.midpoints.size()) +
                     " midpoint values, the subdivided keyframe has " +
                     std::to_string(st->midpoint_count()) + " midpoints");
    // The §4 normals the vertex residual used (of the skinned positions), per vertex.
    m.residual_normals.resize(nv);
    gather_normals(kf->normal_plan, m.normals, m.residual_normals);
    decode_subdivided(*kf, *st, m.residual_normals, m.residual.midpoints, m.residual.midpoint_step,
                      m.unsubdivided, out, normals, same_topology);
  } else {
    if (normals) {
      out.normals.resize(nv);
      weld_normals(m.positions, kf->triangles, kf->normal_plan, m.normals);
      gather_normals(kf->normal_plan, m.normals, out.normals);
    } else {
      out.normals.clear();
    }
    if (!same_topology || out.subdivided) {
      out.uvs = kf->uvs;
      out.triangles = kf->triangles;
      out.submeshes = kf->submeshes;
      internal::DecoderAccess::topology_owner(out) = kf.get();
      out.subdivided = false;
    }
  }
  out.frame = i;
  out.keyframe = entry.keyframe;
  out.interpolated = interpolated;
  out.residual = residual;
  return {};
}

Mesh DecodedFrame::to_mesh(bool with_normals) const {
  Mesh m;
  m.positions = positions;
  m.triangles = triangles;
  if (with_normals && !normals.empty() && normals.size() == positions.size()) {
    m.normals = normals;
    m.normal_triangles = triangles;
  }
  if (!uvs.empty()) {
    m.uvs = uvs;
    m.uv_triangles = triangles;
  }
  for (std::size_t s = 0; s < submeshes.size(); ++s) {
    Material mat;
    mat.name = "material_" + std::to_string(s);
    mat.diffuse = submeshes[s].diffuse;
    if (submeshes[s].texture != format::kNone)
      mat.texture = texture_name(submeshes[s].texture, format::kTextureFormatPng);
    m.materials.push_back(mat);
    m.submeshes.push_back({submeshes[s].first_triangle, submeshes[s].triangle_count,
                           MaterialIndex(std::uint32_t(s))});
  }
  return m;
}

std::vector<std::uint8_t> DecodedFrame::canonical_bytes() const {
  std::vector<std::uint8_t> out;
  out.reserve(16 + positions.size() * 20 + triangles.size() * 12);
  auto u32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(v >> (8 * k)));
  };
  auto f32 = [&](float x) {
    std::uint32_t u;
    std::memcpy(&u, &x, 4);
    u32(u);
  };
  u32(std::uint32_t(positions.size()));
  u32(std::uint32_t(triangles.size()));
  u32(uvs.empty() ? 0u : 1u);
  u32(0);
  for (const Vec3f& p : positions) {
    f32(p.x());
    f32(p.y());
    f32(p.z());
  }
  for (const Vec2f& t : uvs) {
    f32(t.x());
    f32(t.y());
  }
  for (const Triangle& t : triangles)
    for (std::uint32_t v : t) u32(v);
  return out;
}

std::string texture_name(std::uint32_t texture, std::uint32_t fmt) {
  return "texture_" + std::to_string(texture) +
         (fmt == format::kTextureFormatJpeg ? ".jpg" : ".png");
}

}  // namespace t3dv
