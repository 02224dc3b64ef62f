// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The built-in sample capture (`t3dv synth`): a procedurally animated, textured human figure,
// meshed independently every frame like a multi-view-stereo reconstruction.
//
// What it makes:
// - an articulated body (about 1.72 m tall, metres, y up, facing +z at the start, feet on
//   y = 0), a skeleton of 21 joints animated by a motion script (stand, raise_arms, wave, walk,
//   squat, bow, kick, turn, hands_on_hips, hands_joined, ball; for custom scripts also the
//   continuous, fast run, dance, jump, crouch, punch, spin) with 0.4 s blends;
// - a smooth implicit surface (polynomial smooth union of round cones, capped cones and a ball
//   around the bones) with non-rigid terms: a breathing chest and a skirt whose hem lags the
//   pelvis like a damped spring;
// - per frame a fresh marching-tetrahedra mesh on a grid with a random sub-voxel offset and
//   0.5 mm vertex noise, so connectivity and vertex count change every frame. Every frame is a
//   closed 2-manifold; topology varies with the pose (hands on hips: genus 2; hands joined over
//   the head: genus 1; a ball in flight: a second component);
// - per-corner UVs into one 1024x1024 atlas (one tile per body part, pattern attached to the
//   bones), or one atlas per frame with a permuted layout and tint.
//
// Everything is a pure function of (options, frame): frames can be made in any order, on any
// thread, and the output files are byte-identical for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "t3dv/index.h"
#include "t3dv/io.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// Options of the sample capture (the `t3dv synth` command line).
struct SynthOptions {
  std::uint32_t frames = 750;  ///< --frames; 1 ... 1,000,000
  std::uint64_t seed = 1;      ///< --seed: noise, grid offsets, script order and timing
  std::uint32_t triangles =
      30000;                     ///< --triangles: approximate per-frame target, 500 ... 2,000,000
  std::string script_path;       ///< --script FILE; empty = the built-in script
  bool per_frame_atlas = false;  ///< --per-frame-atlas
  double fps = 25.0;             ///< frame rate, (0, 1000]
};

/// One action of the timeline: frames [first, last] inclusive.
struct SynthSegment {
  std::string action;
  std::uint32_t first = 0, last = 0;
  bool hold = false;  ///< the action is a static pose (after its blend-in)
};

/// One generated frame: the mesh (one submesh, one material with a texture) and the ground
/// truth joint positions (in joint_names() order) and action label.
struct SynthFrame {
  Mesh mesh;
  std::vector<Vec3f> joints;
  std::string label;
};

/// The motion script format (`--script FILE`), one action per line:
///
///     # comment
///     action seconds [speed=X] [amplitude=X] [blend=S]
///
/// `action` is one of synth_action_names(); `seconds` in (0, 3600]; `speed` (0.1 ... 10)
/// scales the rate of cyclic actions; `amplitude` (0 ... 1.5) scales the pose's departure
/// from standing; `blend` (0 ... 2 s, default 0.4) is the cross-fade from the previous action.
/// Seed 1 plays the script as written; any other seed shuffles the lines and scales each
/// duration by a factor in [0.7, 1.3]. A timeline shorter than `frames` is looped.
std::vector<std::string> synth_action_names();
/// The built-in script, in the format above.
const std::string& synth_default_script();

/// The sample capture for a set of options.
class SynthCapture {
 public:
  /// Reads (or takes the built-in) script, shuffles and retimes it for the seed and lays it
  /// out over `frames` frames.
  /// Errors: kInvalidArgument (options out of range), kNotFound (script file), kParseError
  /// ("file:line: ..." for a bad line or an unknown action, listing the known ones).
  static Result<SynthCapture> create(const SynthOptions& options);

  const SynthOptions& options() const;
  std::uint32_t frame_count() const;
  double fps() const;
  /// Action label of frame f. Precondition: f < frame_count().
  const std::string& label(FrameIndex f) const;
  /// The timeline: consecutive segments covering frames 0 ... frame_count() - 1.
  const std::vector<SynthSegment>& segments() const;
  /// Names of the joints, in the order of SynthFrame::joints ("pelvis", "spine", ...).
  std::vector<std::string> joint_names() const;
  /// Joint positions of frame f (cheap: no meshing). Errors: kInvalidArgument (f out of range).
  Result<std::vector<Vec3f>> joints(FrameIndex f) const;
  /// Meshes frame f. Deterministic, thread-safe, independent of other frames.
  /// Errors: kInvalidArgument (f out of range).
  Result<SynthFrame> frame(FrameIndex f) const;
  /// The texture atlas (RGB, 1024x1024) of frame f: the same for every frame unless
  /// per_frame_atlas. Errors: kInvalidArgument (f out of range).
  Result<Image> atlas(FrameIndex f) const;
  /// File names used by write_synth_capture for frame f ("frame_00000.obj", its texture).
  std::string frame_file_name(FrameIndex f) const;
  std::string texture_file_name(FrameIndex f) const;

  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
};

/// How fast, continuous and non-repeating a performance is (issue 23's script statistics),
/// measured on joint positions (one vector per frame, synth's joint order: joint_names()).
struct MotionStatsOptions {
  /// A frame is still when every joint moved less than hold_speed / fps since the previous
  /// frame (m/s); a hold is a run of still frames.
  double hold_speed = 0.05;
  /// Two frames are the same pose when, with the pelvis at the origin and the hips' line
  /// turned onto +x (heading removed), every joint is within this distance (metres)...
  double recur_distance = 0.05;
  /// ... and an exact repeat when every joint is within this one.
  double exact_distance = 0.01;
  /// Only frames more than this far apart count (seconds), so that slow motion is no recurrence.
  double recur_gap = 1.0;
};

struct MotionStats {
  std::uint32_t frames = 0;
  double fps = 0;
  double longest_hold_seconds = 0;       ///< the longest run of still frames (frames / fps)
  std::uint32_t longest_hold_first = 0;  ///< its first frame
  double still_fraction = 0;             ///< frames that are still
  double recurring_fraction = 0;         ///< frames with the same pose > recur_gap away
  double exact_repeat_fraction = 0;      ///< frames with an exact repeat > recur_gap away
  std::uint32_t exact_repeat_frames = 0;
  /// Over frames, the smallest max-joint distance to any frame > recur_gap away, metres:
  /// the median and the minimum (how close the performance ever comes to repeating itself).
  double nearest_far_median = 0, nearest_far_min = 0;
  double mean_joint_speed = 0;  ///< m/s, mean over frames and joints
};

/// The joint names of synth's captures, in joint order (labels.json's "joints" keys).
std::vector<std::string> synth_joint_names();
/// Statistics of `joints` (frames × joints; at least the pelvis and both hips, in synth's order)
/// at `fps`. Errors: kInvalidArgument (fps not positive, frames with too few joints).
Result<MotionStats> motion_stats(const std::vector<std::vector<Vec3f>>& joints, double fps,
                                 const MotionStatsOptions& options = {});
/// The same for a synthesised capture, from SynthCapture::joints (no meshing).
Result<MotionStats> motion_stats(const SynthCapture& capture,
                                 const MotionStatsOptions& options = {});
/// One line: "longest hold 0.12 s, still 3.0 %, recurring 0.0 %, exact repeats 0 (0.0 %),
/// nearest far pose median 0.214 m min 0.081 m, mean joint speed 0.93 m/s".
std::string format_motion_stats(const MotionStats& stats);

/// What write_synth_capture made (for the tool's summary).
struct SynthWriteSummary {
  struct FrameStats {
    std::size_t vertices = 0, triangles = 0, components = 0;
    long genus = 0;
    bool closed_manifold = false;
  };
  std::vector<FrameStats> frames;
  std::vector<SynthSegment> segments;
  std::uint64_t bytes_written = 0;
  std::size_t files_written = 0;
};

/// Writes DIR/frame_00000.obj ... (5-digit numbers, more when needed), capture.mtl and
/// texture.png — or, with per_frame_atlas, frame_00000.mtl + texture_00000.png ... per frame —
/// and labels.json: {"fps": F, "frames": [{"label": "...", "joints": {"pelvis": [x, y, z], ...}},
/// ...], "actions": [{"label", "first", "last"}, ...]}. Creates DIR if needed. Frames are made
/// in parallel on the current TBB arena; the bytes do not depend on the thread count. Every file
/// is written atomically. `progress` (called from worker threads, serialised) gets the number
/// of frames done and the total. `summary`, when given, receives per-frame statistics.
/// Errors: those of SynthCapture::create, kIoError (directory or files).
Status write_synth_capture(
    const SynthOptions& options, const std::string& dir,
    const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    SynthWriteSummary* summary = nullptr);

}  // namespace t3dv
