// The topology dictionary (paper §4, §5.1; spec/dictionary.md): topology classes learned by the
// leader rule, the Markov graph of class transitions, cycle occurrences, reclassification of
// isolated patterns, class annotations, action segments and queries.
//
// The dictionary sees frames only through a ShapeOracle (a dissimilarity in [0,1]), so it does
// not depend on how shapes are described (the library's aMRG/SIM is one oracle, internal).
// Skim levels are in t3dv/skim.h, the byte layout in t3dv/dictionary_io.h; recognition is
// internal (`t3dv recognize`).
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: the free functions touch only their
// arguments and are reentrant; a Dictionary is a value (copy it, or share it read-only).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv {

/// What the dictionary needs to know about the frames' shapes.
///
/// Contract: dissimilarity(a, b) is in [0, 1], symmetric, 0 for identical shapes; it need NOT
/// satisfy the triangle inequality. lower_bound(a, b) <= dissimilarity(a, b) always (a proven
/// bound, cheaper to compute); the default 0 disables pruning. Both may be called with a == b.
/// Implementations must be safe to call from one thread at a time (no concurrency required).
class ShapeOracle {
 public:
  virtual ~ShapeOracle() = default;
  virtual std::uint32_t frame_count() const = 0;
  /// Precondition: a, b < frame_count().
  virtual double dissimilarity(FrameIndex a, FrameIndex b) const = 0;
  /// A value proven <= dissimilarity(a, b); default 0 (no pruning).
  virtual double lower_bound(FrameIndex /*a*/, FrameIndex /*b*/) const { return 0.0; }
};

// ------------------------------------------------------------------------------------------
// Classes (Eq. 3–4 as the leader rule)

/// Options of class learning.
struct ClusteringOptions {
  double tau = 0.1;  ///< same class iff dissimilarity < tau; must be in (0, 1]
  /// Use oracle.lower_bound to skip leaders (exact: lower_bound >= tau proves no match).
  bool use_lower_bound = true;
};

/// Counters of one learning or recognition run.
struct SimStats {
  std::uint64_t sim_calls = 0;          ///< calls of the (expensive) dissimilarity
  std::uint64_t lower_bound_calls = 0;  ///< calls of the lower bound
  std::uint64_t pruned = 0;             ///< candidate leaders skipped by the lower bound
};

/// A partition of the frames into classes numbered in creation order.
struct Clustering {
  std::vector<ClusterIndex> frame_class;  ///< per frame, its class
  std::vector<FrameIndex> leaders;        ///< per class, its leader (first frame)
  SimStats stats;
  std::uint32_t class_count() const { return static_cast<std::uint32_t>(leaders.size()); }
};

/// Learns classes by the leader rule: frames in time order; frame t joins the earliest-created
/// class whose leader has dissimilarity < tau with t, else founds a new class. Candidate
/// leaders are tried in creation order; one whose lower bound is >= tau is skipped without a
/// dissimilarity call, so the partition is identical to the exhaustive rule's.
/// Errors: kInvalidArgument for an empty oracle, tau outside (0, 1], or an oracle value that is
/// not a finite number in [0, 1].
Result<Clustering> cluster_leader_rule(const ShapeOracle& oracle, const ClusteringOptions& options);

/// The reference implementation: the same rule with no pruning (every leader created before t is
/// compared until the first match). For tests and for measuring the pruning.
Result<Clustering> cluster_leader_rule_exhaustive(const ShapeOracle& oracle, double tau);

/// Options of the reclassification of isolated patterns (§5.1).
struct IsolatedPatternOptions {
  bool enabled = true;
  std::uint32_t max_run = 2;    ///< an isolated run has at most this many frames
  std::uint32_t min_flank = 2;  ///< the runs of c_i on both sides have at least this many frames
  double tau_factor = 2.0;      ///< relaxed threshold = tau_factor * tau
};

/// What reclassify_isolated did.
struct ReclassificationReport {
  std::uint32_t runs_reclassified = 0;
  std::uint32_t frames_reclassified = 0;
  std::uint32_t classes_removed = 0;  ///< classes emptied and dropped (ids renumbered)
  SimStats stats;
};

/// Reclassifies isolated patterns {c_i x>=min_flank, c_j x<=max_run, c_i x>=min_flank}
/// (spec/dictionary.md §4): the run of c_j joins c_i when every frame f of it has
/// dissimilarity(f, leader(c_i)) < tau_factor*tau, unless c_i itself loses frames in this pass,
/// or the run holds the leader of a c_j that keeps other frames. Decisions are taken on the runs
/// as they are on entry (one pass, no cascade). Emptied classes are removed and the others
/// renumbered keeping their creation order; every leader stays its class's first frame.
/// Errors: kInvalidArgument if `clustering` does not match the oracle's frame count, or for
/// invalid options.
Result<ReclassificationReport> reclassify_isolated(const ShapeOracle& oracle, double tau,
                                                   const IsolatedPatternOptions& options,
                                                   Clustering& clustering);

// ------------------------------------------------------------------------------------------
// Markov graph (§4.2, Eq. 5)

/// Number of frame pairs (t, t+1) with class(t) = from and class(t+1) = to.
struct TransitionCount {
  ClusterIndex from;
  ClusterIndex to;
  std::uint32_t count = 0;
  auto operator<=>(const TransitionCount&) const = default;
};

/// Transition counts of a class sequence, self transitions included, sorted by (from, to);
/// zero counts are not listed. Their sum is frame_class.size() - 1 (0 for fewer than 2 frames).
std::vector<TransitionCount> count_transitions(const std::vector<ClusterIndex>& frame_class);

/// The weighted directed graph G = (C, E) derived from integer transition counts.
class MarkovGraph {
 public:
  MarkovGraph() = default;
  /// Precondition: every class id in `counts` < class_sizes.size(); counts sorted and unique.
  MarkovGraph(std::vector<std::uint32_t> class_sizes, std::vector<TransitionCount> counts);

  std::uint32_t class_count() const { return static_cast<std::uint32_t>(sizes_.size()); }
  std::uint64_t frame_count() const { return frames_; }
  std::uint32_t class_size(ClusterIndex c) const { return sizes_[c.value()]; }
  const std::vector<TransitionCount>& counts() const { return counts_; }

  /// P(c) = N_c / T (0 when T = 0).
  double occurrence(ClusterIndex c) const;
  /// Eq. 5: P(to | from) = count(from, to) / sum over c != from of count(from, c), for to != from;
  /// 0 for to == from or when `from` is never left.
  double transition(ClusterIndex from, ClusterIndex to) const;
  /// count(c, c) / sum over all x of count(c, x): the probability that the next frame stays in c
  /// (0 when c has no outgoing pair, i.e. only the last frame is in c).
  double stay(ClusterIndex c) const;
  std::uint32_t count(ClusterIndex from, ClusterIndex to) const;

  /// The counts with from == c (self transition included), by increasing `to`.
  std::span<const TransitionCount> outgoing(ClusterIndex c) const {
    return {counts_.data() + out_begin_[c.value()], counts_.data() + out_begin_[c.value() + 1]};
  }
  /// The counts with to == c (self transition included), by increasing `from`.
  std::vector<TransitionCount> incoming(ClusterIndex c) const;
  /// Sum of count(c, x) over x != c: how often the sequence leaves c (Eq. 5's denominator).
  std::uint64_t leave_count(ClusterIndex c) const { return leave_[c.value()]; }

  /// N+(c) = {x != c : P(x|c) > 0}, by decreasing P(x|c), ties by increasing id.
  std::vector<ClusterIndex> successors(ClusterIndex c) const;
  /// N-(c) = {x != c : P(c|x) > 0}, by decreasing P(c|x), ties by increasing id.
  std::vector<ClusterIndex> predecessors(ClusterIndex c) const;

 private:
  std::vector<std::uint32_t> sizes_;
  std::uint64_t frames_ = 0;
  std::vector<TransitionCount> counts_;         // sorted by (from, to)
  std::vector<std::uint32_t> out_begin_;        // CSR over counts_ by `from`
  std::vector<std::uint64_t> leave_;            // per class, sum of count(c, x), x != c
  std::vector<std::uint64_t> out_total_;        // per class, sum of count(c, x)
  std::vector<std::vector<std::uint32_t>> in_;  // per class, indices into counts_ with to == c
};

// ------------------------------------------------------------------------------------------
// Cycles

/// A cycle occurrence: consecutive visits of a junction class. With the class timeline cut into
/// maximal runs, runs a < b of the same class J with no run of J between them give the
/// occurrence [first, last] = [last frame of run a, first frame of run b]; first and last are in
/// J, every frame strictly between is in another class.
struct CycleOccurrence {
  FrameIndex first;
  FrameIndex last;
  ClusterIndex junction;
  std::uint32_t size = 0;       ///< last - first + 1 (frames of [first, last])
  std::uint32_t run_count = 0;  ///< runs from a to b inclusive (>= 3)
  double relevance = 0;         ///< product of P(next|prev) (Eq. 5) over the run changes
  std::uint32_t cycle = 0;      ///< index into Dictionary::cycles, or kNoCycle
  static constexpr std::uint32_t kNoCycle = 0xFFFFFFFFu;
};

/// Occurrences with the same class sequence (runs a..b), i.e. one cycle L of G traversed.
struct Cycle {
  std::vector<ClusterIndex> classes;       ///< junction first and last
  std::vector<std::uint32_t> occurrences;  ///< indices into the occurrence list, in time order
  double mean_size = 0;                    ///< mean occurrence size in frames
  double relevance = 0;                    ///< P(L), the same for every occurrence
};

/// Caps that bound cycle detection on adversarial timelines.
struct CycleOptions {
  std::uint32_t max_occurrences = 1u << 20;  ///< further occurrences are not listed
  std::uint32_t max_cycle_runs = 256;        ///< longer occurrences are listed but not grouped
};

struct CycleSet {
  std::vector<CycleOccurrence> occurrences;  ///< by first frame
  std::vector<Cycle> cycles;                 ///< by first occurrence
  bool truncated = false;                    ///< max_occurrences was reached
};

/// Finds every cycle occurrence of a class timeline in one pass (no recursion); O(T) plus the
/// grouping, which touches at most max_cycle_runs runs per occurrence.
/// Precondition: graph built from the same timeline.
CycleSet find_cycles(const std::vector<ClusterIndex>& frame_class, const MarkovGraph& graph,
                     const CycleOptions& options = {});

// ------------------------------------------------------------------------------------------
// The dictionary

/// One topology class.
struct DictionaryClass {
  FrameIndex leader;            ///< its first frame (the frame whose descriptor defines it)
  std::uint32_t size = 0;       ///< N_i
  std::string label;            ///< majority training label, empty when unlabelled
  double label_confidence = 0;  ///< share of the class's frames carrying `label`
  /// The leader's shape descriptor, opaque to the dictionary (the aMRG bytes, supplied by the
  /// caller) so that recognition needs nothing but the file.
  std::vector<std::uint8_t> leader_descriptor;
};

/// The learned dictionary of one training sequence.
struct Dictionary {
  double tau = 0.1;
  double fps = 25.0;
  std::vector<ClusterIndex> frame_class;  ///< per frame
  std::vector<DictionaryClass> classes;   ///< by id (creation order)
  MarkovGraph graph;                      ///< from the transition counts
  CycleSet cycles;

  std::uint32_t frame_count() const { return static_cast<std::uint32_t>(frame_class.size()); }
  std::uint32_t class_count() const { return static_cast<std::uint32_t>(classes.size()); }
};

struct DictionaryOptions {
  ClusteringOptions clustering;
  IsolatedPatternOptions isolated;
  CycleOptions cycles;
  double fps = 25.0;  ///< frames per second of the training sequence (> 0)
};

/// Report of learn_dictionary.
struct LearningReport {
  SimStats clustering;
  ReclassificationReport reclassification;
  std::uint32_t classes_before_reclassification = 0;
};

/// Classes (leader rule), isolated-pattern reclassification, transition counts and cycles.
/// Labels and descriptors are attached afterwards (annotate_classes; leader_descriptor).
/// Errors: those of cluster_leader_rule; kInvalidArgument for fps <= 0.
Result<Dictionary> learn_dictionary(const ShapeOracle& oracle, const DictionaryOptions& options,
                                    LearningReport* report = nullptr);

/// Rebuilds sizes, graph and cycles from frame_class (after editing it).
/// Errors: kInvalidArgument when frame_class names a class >= classes.size() or a class is
/// empty, or when a class's leader is not its first frame.
Status rebuild_derived(Dictionary& dict, const CycleOptions& options = {});

// ------------------------------------------------------------------------------------------
// Annotations (§4.3)

/// Gives each class the majority label of its frames in `frame_labels` (one per frame; empty
/// strings are "no label" and do not vote). Ties go to the lexicographically smallest label.
/// confidence = votes of the winner / class size.
/// Errors: kInvalidArgument when frame_labels.size() != dict.frame_count().
Status annotate_classes(Dictionary& dict, const std::vector<std::string>& frame_labels);

/// A maximal run of one label on a timeline.
struct ActionSegment {
  std::string label;
  FrameIndex first;  ///< first source frame of the run
  FrameIndex last;   ///< last source frame of the run (inclusive)
};

/// Maximal runs of equal consecutive labels; runs of the empty label are not actions and are
/// left out.
std::vector<ActionSegment> action_segments(const std::vector<std::string>& frame_labels);

/// Action segments along a timeline (source frames in output order; a cut splits a segment
/// only if the label changes). Precondition: every timeline frame < frame_labels.size().
std::vector<ActionSegment> action_segments(const std::vector<std::string>& frame_labels,
                                           const std::vector<FrameIndex>& timeline);

/// Per frame, the label of its class.
std::vector<std::string> class_labels_per_frame(const Dictionary& dict);

// ------------------------------------------------------------------------------------------
// Queries (§4.3)

/// An inclusive range of frames.
struct FrameRange {
  FrameIndex first;
  FrameIndex last;
  auto operator<=>(const FrameRange&) const = default;
};

/// Maximal ranges of frames whose class carries `label` (none when the label is unknown).
std::vector<FrameRange> frames_with_label(const Dictionary& dict, const std::string& label);

/// Maximal ranges of frames in class c. Errors: kInvalidArgument when c is not a class.
Result<std::vector<FrameRange>> frames_of_class(const Dictionary& dict, ClusterIndex c);

/// The class a shape falls in by the leader rule: the earliest-created class whose leader has
/// compare(leader frame) < tau; nullopt when none does. `compare` returns the dissimilarity of
/// the query shape to a training frame's shape (a finite value in [0, 1]).
/// Errors: kInvalidArgument when compare returns a value outside [0, 1].
Result<std::optional<ClusterIndex>> class_of_shape(
    const Dictionary& dict, const std::function<double(FrameIndex leader)>& compare,
    std::uint64_t* sim_calls = nullptr);

}  // namespace t3dv
