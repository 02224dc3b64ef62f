// Script statistics of a performance: holds, recurring poses, joint speed (issue 23).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "body.h"
#include "t3dv/internal/synth.h"

namespace t3dv {
namespace {

// Joint positions with the pelvis at the origin and the heading (the hips' line in the ground
// plane) turned onto +x.
std::vector<synth::Vec3> body_frame(const std::vector<Vec3f>& joints) {
  const synth::Vec3 pelvis = joints[synth::kPelvis].cast<double>();
  const synth::Vec3 hips =
      (joints[synth::kLHip] - joints[synth::kRHip]).cast<double>();  // left = +x at rest
  const double yaw = std::atan2(hips.z(), hips.x());
  const synth::Mat3 r = Eigen::AngleAxisd(yaw, synth::Vec3::UnitY()).toRotationMatrix();
  std::vector<synth::Vec3> out;
  out.reserve(joints.size());
  for (const Vec3f& j : joints) out.push_back(r * (j.cast<double>() - pelvis));
  return out;
}

double max_distance(const std::vector<synth::Vec3>& a, const std::vector<synth::Vec3>& b) {
  double d = 0;
  for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, (a[j] - b[j]).norm());
  return d;
}

}  // namespace

std::vector<std::string> synth_joint_names() {
  std::vector<std::string> out;
  for (int j = 0; j < synth::kJointCount; ++j) out.emplace_back(synth::joint_name(j));
  return out;
}

Result<MotionStats> motion_stats(const std::vector<std::vector<Vec3f>>& joints, double fps,
                                 const MotionStatsOptions& o) {
  if (!(fps > 0)) return invalid_argument("motion_stats: fps must be positive");
  const std::size_t n = joints.size();
  for (const auto& f : joints) {
    if (f.size() < std::size_t(synth::kRHip) + 1 || f.size() != joints[0].size()) {
      return invalid_argument("motion_stats: every frame needs the same joints, hips included");
    }
  }
  MotionStats st;
  st.frames = std::uint32_t(n);
  st.fps = fps;
  if (n == 0) return st;

  // Holds and speed.
  const double still_step = o.hold_speed / fps;
  std::uint32_t run = 0, run_first = 0, still = 0;
  double speed_sum = 0;
  std::size_t speed_count = 0;
  for (std::size_t f = 1; f < n; ++f) {
    double step = 0;
    for (std::size_t j = 0; j < joints[f].size(); ++j) {
      const double d = (joints[f][j] - joints[f - 1][j]).cast<double>().norm();
      step = std::max(step, d);
      speed_sum += d * fps;
      ++speed_count;
    }
    if (step < still_step) {
      if (run == 0) run_first = std::uint32_t(f);
      ++run;
      ++still;
      if (run / fps > st.longest_hold_seconds) {
        st.longest_hold_seconds = run / fps;
        st.longest_hold_first = run_first;
      }
    } else {
      run = 0;
    }
  }
  st.still_fraction = double(still) / double(n);
  st.mean_joint_speed = speed_count ? speed_sum / double(speed_count) : 0;

  // Recurrence: every pair of frames more than recur_gap apart.
  std::vector<std::vector<synth::Vec3>> body(n);
  for (std::size_t f = 0; f < n; ++f) body[f] = body_frame(joints[f]);
  const std::size_t gap = std::size_t(std::floor(o.recur_gap * fps)) + 1;
  std::vector<double> nearest(n, INFINITY);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + gap; b < n; ++b) {
      const double d = max_distance(body[a], body[b]);
      nearest[a] = std::min(nearest[a], d);
      nearest[b] = std::min(nearest[b], d);
    }
  }
  std::uint32_t recurring = 0, exact = 0;
  std::vector<double> finite;
  for (double d : nearest) {
    if (!std::isfinite(d)) continue;
    finite.push_back(d);
    recurring += d < o.recur_distance;
    exact += d < o.exact_distance;
  }
  st.recurring_fraction = double(recurring) / double(n);
  st.exact_repeat_frames = exact;
  st.exact_repeat_fraction = double(exact) / double(n);
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    st.nearest_far_median = finite[finite.size() / 2];
    st.nearest_far_min = finite.front();
  }
  return st;
}

Result<MotionStats> motion_stats(const SynthCapture& capture, const MotionStatsOptions& o) {
  std::vector<std::vector<Vec3f>> joints;
  joints.reserve(capture.frame_count());
  for (std::uint32_t f = 0; f < capture.frame_count(); ++f) {
    T3DV_ASSIGN_OR_RETURN(std::vector<Vec3f> j, capture.joints(FrameIndex(f)));
    joints.push_back(std::move(j));
  }
  return motion_stats(joints, capture.fps(), o);
}

std::string format_motion_stats(const MotionStats& s) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "longest hold %.2f s, still %.1f %%, recurring %.1f %%, exact repeats %u "
                "(%.1f %%), nearest far pose median %.3f m min %.3f m, mean joint speed %.2f m/s",
                s.longest_hold_seconds, 100 * s.still_fraction, 100 * s.recurring_fraction,
                s.exact_repeat_frames, 100 * s.exact_repeat_fraction, s.nearest_far_median,
                s.nearest_far_min, s.mean_joint_speed);
  return buf;
}

}  // namespace t3dv
