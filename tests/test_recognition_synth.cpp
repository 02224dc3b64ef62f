// Recognition with the real aMRG/SIM on small synth captures (spec/dictionary.md §10): the
// training capture reproduces its own classes, and on another performance the label transfer
// and smoothing, then the learned label switches, raise the frame label accuracy at a fraction of
// the exhaustive SIM calls. (The acceptance figures on 750-frame captures are
// bench_dictionary_sweep's.)
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "t3dv/dictionary.h"
#include "t3dv/internal/recognition.h"
#include "t3dv/internal/reeb_oracle.h"
#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"

namespace t3dv {
namespace {

constexpr std::uint32_t kFrames = 200;  // the label-transfer captures (a short script)

struct Capture {
  std::vector<ReebGraph> graphs;
  std::vector<std::string> labels;
};

/// Both captures play one short script (seed 2 shuffles and retimes it), so the test
/// performance holds the training's actions in another order.
std::string script_file() {
  const auto path = std::filesystem::temp_directory_path() /
                    ("t3dv_recognition_synth_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << "stand 1.5\nraise_arms 2\nsquat 2\nhands_on_hips 2\n";
  return path.string();
}

Capture make_capture(std::uint64_t seed, const std::string& script, std::uint32_t frames,
                     std::uint32_t triangles) {
  SynthOptions o;
  o.seed = seed;
  o.script_path = script;
  o.frames = frames;
  o.triangles = triangles;
  auto cap = SynthCapture::create(o);
  EXPECT_TRUE(cap.ok());
  Capture c;
  c.graphs.resize(frames);
  for (std::uint32_t f = 0; f < frames; ++f) c.labels.push_back(cap->label(FrameIndex(f)));
  tbb::parallel_for(std::uint32_t(0), frames, [&](std::uint32_t f) {
    auto frame = cap->frame(FrameIndex(f));
    ASSERT_TRUE(frame.ok());
    auto g = analyze_mesh(frame->mesh);
    ASSERT_TRUE(g.ok());
    c.graphs[f] = std::move(g).value();
  });
  return c;
}

Dictionary learn_from(const Capture& c) {
  std::vector<const ReebGraph*> g;
  for (const auto& x : c.graphs) g.push_back(&x);
  ReebOracle oracle(g);
  auto d = learn_dictionary(oracle, {});
  EXPECT_TRUE(d.ok());
  EXPECT_TRUE(annotate_classes(*d, c.labels).ok());
  return std::move(d).value();
}

class RecognitionSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string script = script_file();
    train_ = new Capture(make_capture(1, script, kFrames, 2000));
    test_ = new Capture(make_capture(2, script, kFrames, 2000));
    std::filesystem::remove(script);
  }
  static void TearDownTestSuite() {
    delete train_;
    delete test_;
  }
  static Dictionary learn() { return learn_from(*train_); }
  static Capture* train_;
  static Capture* test_;
};
Capture* RecognitionSynth::train_ = nullptr;
Capture* RecognitionSynth::test_ = nullptr;

TEST(RecognitionSynthSelf, TrainingCaptureReproducesItsClasses) {
  // The built-in script, seed 2, 300 frames at 4,000 triangles: a capture on which the result
  // pass without training's rule 2 (spec §4) reproduced only 292 of 300 frames.
  const Capture c = make_capture(2, "", 300, 4000);
  const std::uint32_t n = std::uint32_t(c.graphs.size());
  const Dictionary d = learn_from(c);
  LeaderComparator self = [&](FrameIndex f, const ClassLeader& l) {
    return f == l.frame ? 0.0 : reeb_dissimilarity(c.graphs[f.value()], c.graphs[l.frame.value()]);
  };
  auto r = recognize_sequence(d, n, self, {});
  ASSERT_TRUE(r.ok());
  std::uint32_t same = 0;
  for (std::uint32_t t = 0; t < n; ++t)
    same += !(*r)[t].provisional && (*r)[t].id == d.frame_class[t].value();
  std::printf("self-recognition: %u of %u frames in their own class (%u classes)\n", same, n,
              d.class_count());
  EXPECT_GE(double(same), 0.99 * n);
}

TEST_F(RecognitionSynth, LabelTransferAndSmoothingOnAnotherPerformance) {
  const Dictionary d = learn();
  LeaderComparator cross = [&](FrameIndex f, const ClassLeader& l) {
    const ReebGraph& g = test_->graphs[f.value()];
    return l.provisional
               ? (f == l.frame ? 0.0 : reeb_dissimilarity(g, test_->graphs[l.frame.value()]))
               : reeb_dissimilarity(g, train_->graphs[d.classes[l.id].leader.value()]);
  };
  auto run = [&](const RecognitionOptions& o, double* calls) {
    auto r = recognize_sequence(d, kFrames, cross, o);
    EXPECT_TRUE(r.ok());
    std::uint32_t right = 0;
    std::uint64_t c = 0;
    for (std::uint32_t t = 0; t < kFrames; ++t) {
      const auto& x = (*r)[t];
      c += x.sim_calls;
      right += x.label_class != kNoLabelClass && d.classes[x.label_class].label == test_->labels[t];
    }
    *calls = double(c) / kFrames;
    return double(right) / kFrames;
  };
  RecognitionOptions plain;
  plain.label_transfer_factor = 0;
  plain.smooth_labels = false;
  RecognitionOptions transfer = plain;
  transfer.label_transfer_factor = 2;
  double c_plain = 0, c_transfer = 0, c_default = 0;
  const double a_plain = run(plain, &c_plain);
  const double a_transfer = run(transfer, &c_transfer);
  const double a_default = run({}, &c_default);
  auto switches = learn_label_switches(d, train_->labels);
  ASSERT_TRUE(switches.ok());
  RecognitionOptions with_switches;
  with_switches.label_switches = &*switches;
  double c_switches = 0;
  const double a_switches = run(with_switches, &c_switches);
  std::printf(
      "label accuracy seed 1 -> 2 (%u classes): plain %.3f, + transfer %.3f, + smoothing "
      "(default) %.3f, + label switches %.3f; %.2f SIM calls/frame\n",
      d.class_count(), a_plain, a_transfer, a_default, a_switches, c_default);
  // The learned switches never cost accuracy here: at 2,000 triangles the classes are so
  // short that a fill up to the next stable run would cross whole actions (0.805 -> 0.620
  // before the validation on the training timeline), and the validation drops such switches.
  // Their gains are measured by bench_dictionary_sweep at 8,000 triangles.
  EXPECT_GE(a_switches, a_default);
  EXPECT_DOUBLE_EQ(c_switches, c_default);  // and cost no SIM call
  EXPECT_GT(a_transfer, a_plain);           // provisional frames now carry labels, some right
  EXPECT_GE(a_default, a_transfer);
  EXPECT_DOUBLE_EQ(c_transfer, c_plain);  // the transfer costs no SIM call
  // Cheaper than comparing with every class (the 25 % figure of issue #4 is measured by
  // bench_dictionary_sweep at 8,000 triangles; at this test's 2,000 SIM is noisier and classes
  // smaller).
  EXPECT_LT(c_default, 0.5 * d.class_count());
}

}  // namespace
}  // namespace t3dv
