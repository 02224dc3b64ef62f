// The dictionary payload's parser (spec/dictionary.md "Serialised layout"; the writer is in
// serialize_write.cpp). Little-endian, no padding.
// The parser checks every count against the remaining bytes and the limits before allocating
// and validates every cross-reference, so damaged or hostile bytes give an error, never a
// crash or an oversized allocation.
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "cycles_internal.h"
#include "runs.h"
#include "t3dv/dictionary_io.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {
namespace {

constexpr std::uint32_t kNoLabel = 0xFFFFFFFFu;

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  Status error(const std::string& what) const {
    return parse_error(at_byte("dictionary payload", pos_, what));
  }
  Status corrupt_at(const std::string& what) const {
    return corrupt(at_byte("dictionary payload", pos_, what));
  }
  // Fails unless `count` items of `item_bytes` each fit in the remaining bytes.
  Status need(std::uint64_t count, std::uint64_t item_bytes, const char* what) const {
    if (item_bytes != 0 && count > remaining() / item_bytes)
      return error(std::string("truncated: ") + what + " needs " + std::to_string(count) + " x " +
                   std::to_string(item_bytes) + " bytes, " + std::to_string(remaining()) +
                   " remain");
    return {};
  }
  template <byte_codec::Field T>
  Result<T> get(const char* what) {
    T3DV_RETURN_IF_ERROR(need(1, sizeof(T), what));
    const T v = byte_codec::load<T>(b_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  Result<std::uint16_t> u16(const char* what) { return get<std::uint16_t>(what); }
  Result<std::uint32_t> u32(const char* what) { return get<std::uint32_t>(what); }
  Result<std::uint64_t> u64(const char* what) { return get<std::uint64_t>(what); }
  Result<double> f64(const char* what) { return get<double>(what); }
  std::span<const std::uint8_t> take(std::size_t n) {  // precondition: need(n, 1) ok
    auto s = b_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
};

// Frame lists as (first, count) runs of consecutive frames.
Status read_frame_runs(Reader& r, std::uint32_t frame_count, std::uint64_t& budget,
                       std::vector<FrameIndex>& out, const char* what) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t n, r.u32(what));
  T3DV_RETURN_IF_ERROR(r.need(n, 8, what));
  std::uint64_t next_min = 0;  // frames strictly increasing
  for (std::uint32_t i = 0; i < n; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t first, r.u32(what));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t count, r.u32(what));
    if (count == 0) return r.corrupt_at(std::string(what) + ": empty run");
    if (first < next_min) return r.corrupt_at(std::string(what) + ": frames not increasing");
    if (std::uint64_t(first) + count > frame_count)
      return r.corrupt_at(std::string(what) + ": frame beyond the sequence");
    if (count > budget)
      return limit_exceeded(at_byte("dictionary payload", r.pos(),
                                    std::string(what) + ": more skim frames than the limit"));
    budget -= count;
    for (std::uint32_t k = 0; k < count; ++k) out.push_back(FrameIndex(first + k));
    next_min = std::uint64_t(first) + count;
  }
  return {};
}

/// Magic, version, flags, the frame and class counts (n, k), τ and the frame rate.
Status read_header(Reader& r, const DictionaryLimits& limits, Dictionary& d, std::uint32_t& n,
                   std::uint32_t& k) {
  T3DV_RETURN_IF_ERROR(r.need(1, 4, "magic"));
  if (std::memcmp(r.take(4).data(), kDictionaryPayloadMagic, 4) != 0)
    return parse_error(at_byte("dictionary payload", 0, "bad magic (expected \"TDIC\")"));
  T3DV_ASSIGN_OR_RETURN(std::uint64_t version, r.u16("version"));
  if (version != kDictionaryPayloadVersion)
    return unsupported(at_byte("dictionary payload", 4,
                               "payload version " + std::to_string(version) +
                                   " (this build reads " +
                                   std::to_string(kDictionaryPayloadVersion) + ")"));
  T3DV_ASSIGN_OR_RETURN(std::uint64_t flags, r.u16("flags"));
  if (flags != 0) return unsupported(at_byte("dictionary payload", 6, "unknown flags"));
  T3DV_ASSIGN_OR_RETURN(n, r.u32("frame count"));
  T3DV_ASSIGN_OR_RETURN(k, r.u32("class count"));
  if (n > limits.max_frames)
    return limit_exceeded(
        at_byte("dictionary payload", 8, std::to_string(n) + " frames exceed the limit"));
  if (k > limits.max_classes)
    return limit_exceeded(
        at_byte("dictionary payload", 12, std::to_string(k) + " classes exceed the limit"));
  if (k > n) return r.corrupt_at("more classes than frames");
  T3DV_ASSIGN_OR_RETURN(d.tau, r.f64("tau"));
  T3DV_ASSIGN_OR_RETURN(d.fps, r.f64("fps"));
  if (!(d.tau > 0 && d.tau <= 1)) return r.corrupt_at("tau outside (0, 1]");
  if (!(d.fps > 0) || !std::isfinite(d.fps)) return r.corrupt_at("fps not a positive number");
  return {};
}

/// What the class timeline says of each class: its first frame and its frame count.
struct ClassFrames {
  std::vector<FrameIndex> first;
  std::vector<std::uint32_t> sizes;
};

/// The class timeline (runs covering every frame exactly once) into d.frame_class.
Result<ClassFrames> read_class_timeline(Reader& r, std::uint32_t n, std::uint32_t k,
                                        Dictionary& d) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t run_count, r.u32("class run count"));
  if (run_count > n) return r.corrupt_at("more class runs than frames");
  T3DV_RETURN_IF_ERROR(r.need(run_count, 8, "class runs"));
  d.frame_class.reserve(n);
  ClassFrames cf{std::vector<FrameIndex>(k, FrameIndex::invalid()),
                 std::vector<std::uint32_t>(k, 0)};
  for (std::uint32_t i = 0; i < run_count; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t c, r.u32("class run"));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t len, r.u32("class run"));
    if (c >= k)
      return r.corrupt_at("class run names class " + std::to_string(c) + " of " +
                          std::to_string(k));
    if (len == 0) return r.corrupt_at("empty class run");
    if (len > n - d.frame_class.size()) return r.corrupt_at("class runs exceed the frame count");
    if (!d.frame_class.empty() && d.frame_class.back().value() == c)
      return r.corrupt_at("adjacent class runs of one class");
    if (!cf.first[c].valid()) cf.first[c] = FrameIndex(std::uint32_t(d.frame_class.size()));
    cf.sizes[c] += len;
    d.frame_class.insert(d.frame_class.end(), len, ClusterIndex(c));
  }
  if (d.frame_class.size() != n)
    return r.corrupt_at("class runs cover fewer frames than the count");
  return cf;
}

/// The label table: distinct, non-empty strings.
Result<std::vector<std::string>> read_labels(Reader& r, const DictionaryLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t label_count, r.u32("label count"));
  if (label_count > limits.max_labels)
    return limit_exceeded(at_byte("dictionary payload", r.pos(), "too many labels"));
  T3DV_RETURN_IF_ERROR(r.need(label_count, 4, "labels"));
  std::vector<std::string> labels;
  labels.reserve(label_count);
  std::set<std::string> seen;
  for (std::uint32_t i = 0; i < label_count; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t len, r.u32("label length"));
    if (len == 0) return r.corrupt_at("empty label");
    if (len > limits.max_label_bytes)
      return limit_exceeded(at_byte("dictionary payload", r.pos(), "label too long"));
    T3DV_RETURN_IF_ERROR(r.need(len, 1, "label"));
    auto s = r.take(len);
    labels.emplace_back(reinterpret_cast<const char*>(s.data()), s.size());
    if (!seen.insert(labels.back()).second) return r.corrupt_at("duplicate label");
  }
  return labels;
}

/// The k class records, each checked against the timeline (leader = first frame, size).
Status read_classes(Reader& r, const ClassFrames& cf, const std::vector<std::string>& labels,
                    const DictionaryLimits& limits, Dictionary& d) {
  const auto k = std::uint32_t(cf.first.size());
  T3DV_RETURN_IF_ERROR(r.need(k, 28, "classes"));
  d.classes.resize(k);
  std::uint64_t descriptor_budget = limits.max_descriptor_bytes;
  for (std::uint32_t c = 0; c < k; ++c) {
    auto& cls = d.classes[c];
    T3DV_ASSIGN_OR_RETURN(std::uint32_t leader, r.u32("class leader"));
    T3DV_ASSIGN_OR_RETURN(cls.size, r.u32("class size"));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t label, r.u32("class label"));
    T3DV_ASSIGN_OR_RETURN(cls.label_confidence, r.f64("label confidence"));
    T3DV_ASSIGN_OR_RETURN(std::uint64_t dlen, r.u64("descriptor length"));
    if (!cf.first[c].valid()) return r.corrupt_at("class " + std::to_string(c) + " has no frame");
    if (FrameIndex(leader) != cf.first[c])
      return r.corrupt_at("class " + std::to_string(c) + ": leader is not its first frame");
    if (cls.size != cf.sizes[c])
      return r.corrupt_at("class " + std::to_string(c) + ": size does not match its frames");
    if (label != kNoLabel && label >= labels.size())
      return r.corrupt_at("class label index out of range");
    if (!(cls.label_confidence >= 0 && cls.label_confidence <= 1))
      return r.corrupt_at("label confidence outside [0, 1]");
    if (label == kNoLabel && cls.label_confidence != 0)
      return r.corrupt_at("confidence without a label");
    if (dlen > descriptor_budget)
      return limit_exceeded(
          at_byte("dictionary payload", r.pos(), "leader descriptors exceed the limit"));
    T3DV_RETURN_IF_ERROR(r.need(dlen, 1, "leader descriptor"));
    descriptor_budget -= dlen;
    cls.leader = FrameIndex(leader);
    if (label != kNoLabel) cls.label = labels[label];
    auto s = r.take(static_cast<std::size_t>(dlen));
    cls.leader_descriptor.assign(s.begin(), s.end());
  }
  return {};
}

/// Transition counts: must be exactly those of the timeline; they make d.graph.
Status read_transitions(Reader& r, const ClassFrames& cf, Dictionary& d) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t edge_count, r.u32("transition count"));
  T3DV_RETURN_IF_ERROR(r.need(edge_count, 12, "transitions"));
  const auto expected = count_transitions(d.frame_class);
  if (edge_count != expected.size())
    return r.corrupt_at("transition counts do not match the class timeline");
  for (std::uint32_t i = 0; i < edge_count; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t from, r.u32("transition"));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t to, r.u32("transition"));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t count, r.u32("transition"));
    const auto& e = expected[i];
    if (e.from.value() != from || e.to.value() != to || e.count != count)
      return r.corrupt_at("transition " + std::to_string(i) + " does not match the class timeline");
  }
  d.graph = MarkovGraph(cf.sizes, expected);
  return {};
}

/// Cycle occurrences: each must be a real occurrence (consecutive visits of its junction),
/// strictly increasing by (first, last); the cycles are derived from them.
Status read_cycles(Reader& r, std::uint32_t k, Dictionary& d) {
  const auto n = std::uint32_t(d.frame_class.size());
  T3DV_ASSIGN_OR_RETURN(std::uint32_t occ_count, r.u32("cycle count"));
  T3DV_RETURN_IF_ERROR(r.need(occ_count, 8, "cycle occurrences"));
  const auto runs = detail::class_runs(d.frame_class);
  if (occ_count > runs.size()) return r.corrupt_at("more cycle occurrences than class runs");
  std::vector<std::uint32_t> run_of_frame(n), prev_same(runs.size(), 0xFFFFFFFFu);
  {
    std::vector<std::uint32_t> last(k, 0xFFFFFFFFu);
    for (std::uint32_t i = 0; i < runs.size(); ++i) {
      for (std::uint32_t t = runs[i].first; t <= runs[i].last; ++t) run_of_frame[t] = i;
      prev_same[i] = last[runs[i].cls.value()];
      last[runs[i].cls.value()] = i;
    }
  }
  d.cycles.occurrences.resize(occ_count);
  for (std::uint32_t i = 0; i < occ_count; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t p, r.u32("cycle occurrence"));
    T3DV_ASSIGN_OR_RETURN(std::uint32_t q, r.u32("cycle occurrence"));
    if (p >= n || q >= n) return r.corrupt_at("cycle occurrence beyond the sequence");
    const std::uint32_t a = run_of_frame[p], b = run_of_frame[q];
    if (runs[a].last != p || runs[b].first != q || prev_same[b] != a)
      return r.corrupt_at("cycle occurrence [" + std::to_string(p) + ", " + std::to_string(q) +
                          "] is not a pair of consecutive visits of one class");
    if (i > 0) {
      const auto& prev = d.cycles.occurrences[i - 1];
      if (!(prev.first.value() < p || (prev.first.value() == p && prev.last.value() < q)))
        return r.corrupt_at("cycle occurrences not increasing");
    }
    d.cycles.occurrences[i].first = FrameIndex(p);
    d.cycles.occurrences[i].last = FrameIndex(q);
  }
  detail::finish_cycles(d.frame_class, d.graph, CycleOptions{}, d.cycles);
  return {};
}

/// The skim levels, in increasing order, of a sequence of n frames.
Status read_skims(Reader& r, std::uint32_t n, const DictionaryLimits& limits,
                  std::vector<SkimLevel>& skims) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t level_count, r.u32("skim level count"));
  if (level_count > limits.max_skim_levels)
    return limit_exceeded(at_byte("dictionary payload", r.pos(), "too many skim levels"));
  T3DV_RETURN_IF_ERROR(r.need(level_count, 12, "skim levels"));
  std::uint64_t budget = limits.max_skim_frames;
  for (std::uint32_t i = 0; i < level_count; ++i) {
    SkimLevel s;
    T3DV_ASSIGN_OR_RETURN(s.level, r.u32("skim level"));
    if (i > 0 && s.level <= skims.back().level) return r.corrupt_at("skim levels not increasing");
    T3DV_RETURN_IF_ERROR(read_frame_runs(r, n, budget, s.stored, "skim stored frames"));
    T3DV_RETURN_IF_ERROR(read_frame_runs(r, n, budget, s.timeline, "skim timeline"));
    skims.push_back(std::move(s));
  }
  return {};
}

}  // namespace

Result<ParsedDictionary> parse_dictionary(std::span<const std::uint8_t> bytes,
                                          const DictionaryLimits& limits) {
  Reader r(bytes);
  ParsedDictionary out;
  Dictionary& d = out.dict;
  std::uint32_t n = 0, k = 0;
  T3DV_RETURN_IF_ERROR(read_header(r, limits, d, n, k));
  T3DV_ASSIGN_OR_RETURN(const ClassFrames cf, read_class_timeline(r, n, k, d));
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::string> labels, read_labels(r, limits));
  T3DV_RETURN_IF_ERROR(read_classes(r, cf, labels, limits, d));
  T3DV_RETURN_IF_ERROR(read_transitions(r, cf, d));
  T3DV_RETURN_IF_ERROR(read_cycles(r, k, d));
  T3DV_RETURN_IF_ERROR(read_skims(r, n, limits, out.skims));
  if (r.remaining() != 0) return r.error(std::to_string(r.remaining()) + " trailing bytes");
  return out;
}

}  // namespace t3dv
