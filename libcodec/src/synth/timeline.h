// The animation as a pure function of time: which action plays, the blended pose, the
// heading, the ball's flight and the non-rigid terms (breathing, the skirt's lagging hem).
#pragma once

#include <vector>

#include "body.h"
#include "script.h"

namespace t3dv::synth {

struct BodyState {
  Pose pose;
  double yaw = 0;
  Skeleton skeleton;
  BodyExtras extras;
};

class Timeline {
 public:
  Timeline(std::vector<TimedSegment> segments, double fps)
      : segments_(std::move(segments)), fps_(fps) {}
  const std::vector<TimedSegment>& segments() const { return segments_; }
  /// Index of the segment playing at time t (clamped to the timeline).
  std::size_t segment_at(double t) const;
  /// Full state at time t (seconds). Deterministic: the hem lag integrates the motion over
  /// the preceding 1.2 s of the script, never earlier generated frames.
  BodyState state(double t) const;

 private:
  struct Sample {
    Pose pose;
    double yaw = 0;
    std::optional<Vec3> ball_center;
    double ball_spin = 0;
  };
  Sample sample(double t, bool with_flight) const;
  Vec3 hem_rest(double t) const;

  std::vector<TimedSegment> segments_;
  double fps_;
};

}  // namespace t3dv::synth
