// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Recognition of new frames against a learned dictionary (paper §5.2; spec/dictionary.md
// "Recognition"): a cascade over the Markov graph starting at the previous frame's class.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t3dv/dictionary.h"

namespace t3dv {

/// A class the recognizer may compare a new frame with: a dictionary class (leader = a training
/// frame) or a provisional class created during recognition (leader = a frame of the new
/// sequence).
struct ClassLeader {
  bool provisional = false;
  std::uint32_t id = 0;  ///< class id, or K-1 for provisional class new-K
  FrameIndex frame;      ///< training frame (dictionary class) or new-sequence frame
};

/// Dissimilarity in [0, 1] of new frame `frame` to the shape of `leader`.
using LeaderComparator = std::function<double(FrameIndex frame, const ClassLeader& leader)>;

struct LabelSwitchModel;

struct RecognitionOptions {
  double tau = 0.1;  ///< match iff dissimilarity < tau; in (0, 1]
  /// Rings of the cascade: 0 = the previous class only, 1 = + N+ and N-, 2 (default) = + their
  /// neighbours, ... `kUnlimited` extends ring by ring over the whole graph and then tries every
  /// class not reached (so nothing the leader rule would match is missed).
  std::uint32_t depth = 2;
  static constexpr std::uint32_t kUnlimited = 0xFFFFFFFFu;
  /// After the first match (ring r), also try the dictionary classes created before it in rings
  /// 0..r+1 and keep the earliest-created match, as the leader rule would (an older class the
  /// sequence moves into wins over the class it leaves when both match). Off: the literal
  /// "first match wins".
  bool refine_earliest = true;
  /// Provisional classes are tried after the dictionary classes of the search (a frame that
  /// matches a learned class gets its label rather than staying in a provisional class).
  bool dictionary_first = false;
  /// When the cascade finds no match within the depth, try every dictionary class it did not
  /// reach (decreasing P(c)) before creating a provisional class. Recovers after a transition
  /// never seen in training, at the cost of up to class_count calls for such frames; a
  /// provisional class then means "a pose the dictionary does not know", not "a pose not near
  /// the previous one".
  bool global_fallback = true;
  /// Label transfer (spec/dictionary.md §10): a provisional class carries the label of the
  /// dictionary class nearest to its leader among those compared when it was created (with the
  /// global fallback: every class), provided that dissimilarity is < label_transfer_factor *
  /// tau. 0 disables the transfer (a provisional class has no label). Must be 0 or >= 1.
  double label_transfer_factor = 2.0;
  /// recognize_sequence only: isolated patterns of the recognised timeline are reclassified as
  /// in training (spec/dictionary.md §4, §10), so that recognising the training sequence
  /// reproduces its reclassified frames too.
  IsolatedPatternOptions isolated;
  /// recognize_sequence only, after the isolated-pattern pass: the same pattern on the label
  /// timeline (a run of at most isolated.max_run frames of one label, or of no label, between
  /// two runs of one other label of at least isolated.min_flank frames each takes that label;
  /// spec/dictionary.md §10). Classes are unchanged. Needs isolated.max_run > 0.
  bool smooth_labels = true;
  /// recognize_sequence only, after the isolated-pattern pass and before the label smoothing
  /// (spec/dictionary.md §10 "Label switches"): when not null, at the end of every recognised
  /// run of dictionary class c with a switch length s > 0 (the LabelSwitch of c -> the next
  /// run's class when training showed it, else class_frames[c]), the last s frames of the run
  /// (at most all of it) and the frames up to the next stable run (more than isolated.max_run
  /// frames) take that stable run's label class, when its label is non-empty and differs from
  /// c's. Not owned; must outlive the call. Null: no relabelling.
  const LabelSwitchModel* label_switches = nullptr;
};

/// "No class" in RecognizedFrame::label_class.
inline constexpr std::uint32_t kNoLabelClass = 0xFFFFFFFFu;

/// Trailing label switch of one transition seen in training (spec/dictionary.md §10 "Label
/// switches"): how many of the last frames of a run of class `from` followed by a run of class
/// `to` the training labels already give to the action that follows (an annotation may switch
/// to the next action before the pose changes).
struct LabelSwitch {
  std::uint32_t from = 0, to = 0;  ///< dictionary class ids, from != to
  std::uint32_t frames = 0;        ///< switch length; 0: training shows no switch here
  std::uint32_t occurrences = 0;   ///< training runs of `from` followed by `to`
  std::uint32_t switched = 0;      ///< of which ended with a switch (>= 1 trailing frame)
};

/// The label switches of a training capture. Kept with the training data only: the stored
/// dictionary (spec/dictionary.md §11) holds class labels, not the per-frame labels this needs.
struct LabelSwitchModel {
  /// Every transition of the training timeline, sorted by (from, to).
  std::vector<LabelSwitch> switches;
  /// Per dictionary class: the switch length of its runs followed by frames of another label,
  /// used for transitions training never showed (0: no switch).
  std::vector<std::uint32_t> class_frames;
  /// The entry of transition from -> to, or nullptr when training never showed it.
  const LabelSwitch* find(std::uint32_t from, std::uint32_t to) const;
};

/// Learns the label switches of `dict`'s training timeline from its frame labels (one per
/// frame, those given to annotate_classes). For each run of class c (frames p..q) followed by
/// a run of class c' != c, with L the label of frame q+1: when L is non-empty and differs from
/// c's class label, the switch length s is the longest suffix of p..q whose frames all carry L,
/// else s = 0. Per transition (c, c'), `frames` is the lower median of s over its occurrences;
/// per class c, `class_frames[c]` is the lower median of s over c's runs whose L is non-empty
/// and differs from c's label (0 if none). Validation: each length is then applied to the
/// training timeline itself as recognize_sequence would (runs of more than `max_run` frames are
/// stable; pass the isolated.max_run of the recognition) — a transition's at each of its
/// boundaries, a class's at every boundary of the class — and set to 0 unless it gives more
/// frames their training label than it takes from them.
/// Errors: kInvalidArgument when frame_labels.size() != dict.frame_count() or frame_class
/// names an unknown class.
Result<LabelSwitchModel> learn_label_switches(const Dictionary& dict,
                                              const std::vector<std::string>& frame_labels,
                                              std::uint32_t max_run = 2);

/// The result for one new frame.
struct RecognizedFrame {
  bool provisional = false;  ///< a provisional class new-K
  std::uint32_t id = 0;      ///< class id, or K-1 for new-K
  std::uint32_t sim_calls = 0;
  /// The dictionary class whose label the frame carries: `id` for a dictionary class; for a
  /// provisional class the class its label was transferred from, or kNoLabelClass (no
  /// dictionary class within label_transfer_factor * tau, or the transfer is off).
  std::uint32_t label_class = kNoLabelClass;
  /// Provisional classes with a transferred label: the dissimilarity of the provisional
  /// class's leader to label_class's leader (in [tau, label_transfer_factor * tau)); 0
  /// otherwise.
  double label_dissimilarity = 0;
  /// The label was given by the temporal smoothing of labels (label_class is then the class
  /// whose label the flanking frames carry, not necessarily the frame's own class).
  bool label_smoothed = false;
  /// The label was given by a learned label switch (RecognitionOptions::label_switches;
  /// label_class is then the class of the stable run that follows).
  bool label_switched = false;
  /// "3" for class 3, "new-2" for the second provisional class (README, `t3dv recognize`).
  std::string name() const;
};

/// Online recognizer (spec/dictionary.md §10): feed frames in order. The first frame (no
/// previous class) is compared with every dictionary class in decreasing P(c) (ties by id).
/// Then with the previous frame in class c: ring 0 = {c}; ring k+1 = for each class of ring k in
/// order, its N+ by decreasing P(x|.) then its N- by decreasing P(.|x), classes not yet
/// enumerated; rings 0..depth are searched and the first match ends the search (then refined,
/// see RecognitionOptions::refine_earliest). No match (after the optional global fallback): a
/// provisional class new-K (leader = this frame) is created, linked to c, and can be matched by
/// later frames; it carries the label of the nearest dictionary class compared for this frame
/// when that is within label_transfer_factor * tau (RecognizedFrame::label_class). Links and
/// transitions that involve provisional classes are counted and take part in later cascades; the
/// dictionary's own counts never change.
class Recognizer {
 public:
  /// `dict` must outlive the recognizer.
  Recognizer(const Dictionary& dict, RecognitionOptions options);

  /// Classifies the next new frame (index = number of frames fed so far).
  /// Errors: kInvalidArgument when compare returns a value outside [0, 1] or NaN, or for
  /// options with tau outside (0, 1] or label_transfer_factor neither 0 nor in [1, inf).
  Result<RecognizedFrame> next(const LeaderComparator& compare);

  std::uint32_t provisional_count() const {
    return static_cast<std::uint32_t>(prov_leader_.size());
  }
  /// The leader (new-sequence frame) of provisional class new-(k+1). Precondition: k <
  /// provisional_count().
  FrameIndex provisional_leader(std::uint32_t k) const { return prov_leader_[k]; }

 private:
  // Node ids: dictionary class c -> c; provisional k -> class_count + k.
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  void neighbours(std::uint32_t node, std::vector<std::uint32_t>& out);
  void visit(std::uint32_t node, std::vector<std::uint32_t>& out);
  void link(std::uint32_t from, std::uint32_t to);
  std::uint64_t leave(std::uint32_t node) const;
  ClassLeader leader_of(std::uint32_t node) const;

  const Dictionary& dict_;
  RecognitionOptions options_;
  std::uint32_t frames_ = 0;
  std::uint32_t prev_ = kNone;
  std::vector<FrameIndex> prov_leader_;
  std::vector<std::pair<std::uint32_t, double>> prov_label_;  // (label class, dissimilarity)
  // Edges with a provisional end, per node: (neighbour, count) out and in lists, and the number
  // of times the node was left towards a provisional class or from a provisional one.
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> extra_out_, extra_in_;
  std::vector<std::uint64_t> extra_leave_;
  std::vector<std::uint32_t> first_order_;  // dictionary classes by decreasing P(c), then id
  std::vector<std::uint32_t> visit_mark_;   // == visit_epoch_: enumerated for the current frame
  std::uint32_t visit_epoch_ = 0;
  std::vector<std::uint32_t> test_mark_;  // == test_epoch_: compared for the current frame
  std::uint32_t test_epoch_ = 0;
};

/// Recognizes a whole new sequence of `frame_count` frames with a Recognizer, then (when
/// options.isolated.enabled) reclassifies isolated patterns of the result with the rules of
/// training (spec/dictionary.md §4): a run of at most max_run frames between two runs of one
/// class c of at least min_flank frames each is a candidate to join c when every frame of it
/// has compare(frame, leader(c)) < tau_factor * tau; a candidate whose target c is itself the
/// class of a candidate is dropped (no class both loses and gains frames); a run holding the
/// leader of a provisional class with other frames stays. Decisions are taken on the runs
/// before the pass; the calls are added to the frames' sim_calls. Moved frames take their new
/// class's label fields. Provisional classes left without frames disappear and the others are
/// renumbered new-1, new-2, ... in creation order. Then (options.label_switches) the learned
/// trailing label switches are applied, and (options.smooth_labels) the labels are smoothed
/// with the same pattern on the label timeline.
Result<std::vector<RecognizedFrame>> recognize_sequence(const Dictionary& dict,
                                                        std::uint32_t frame_count,
                                                        const LeaderComparator& compare,
                                                        const RecognitionOptions& options);

}  // namespace t3dv
