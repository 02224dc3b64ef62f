// Blending, heading, ball flight and the non-rigid terms of the performer.
#include "timeline.h"

#include <algorithm>
#include <cmath>

namespace t3dv::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// The hem is a damped spring (1.3 Hz, damping ratio 0.3) driven by the acceleration of its
// rest position; its displacement is the convolution of that acceleration with the spring's
// impulse response, sampled every 20 ms over the last 1.2 s.
constexpr double kHemOmega = 2 * kPi * 1.3;
constexpr double kHemZeta = 0.3;
constexpr double kHemStep = 0.02;
constexpr int kHemSamples = 60;
constexpr double kHemMaxOffset = 0.09;

}  // namespace

std::size_t Timeline::segment_at(double t) const {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double x, const TimedSegment& s) { return x < s.start; });
  return it == segments_.begin() ? 0 : std::size_t(it - segments_.begin()) - 1;
}

Timeline::Sample Timeline::sample(double t, bool with_flight) const {
  t = std::max(t, 0.0);
  const std::size_t k = segment_at(t);
  const TimedSegment& seg = segments_[k];
  const double tau = t - seg.start;
  const ActionSample cur = sample_action(seg.entry.action, seg.entry.params, tau, seg.duration);
  Sample out;
  out.pose = cur.pose;
  out.yaw = seg.yaw0 + cur.yaw;
  const double blend = seg.entry.params.blend;
  if (k > 0 && tau < blend) {
    // Cross-fade: the previous action keeps playing while it fades out.
    const TimedSegment& prev = segments_[k - 1];
    const ActionSample p =
        sample_action(prev.entry.action, prev.entry.params, tau + prev.duration, prev.duration);
    const double w = smoothstep(tau / blend);
    out.pose = lerp(p.pose, cur.pose, w);
    const double prev_yaw =
        seg.yaw0 + p.yaw - action_total_yaw(prev.entry.action, prev.entry.params, prev.duration);
    out.yaw = prev_yaw + (out.yaw - prev_yaw) * w;
  }
  if (with_flight && cur.flight) {
    // Released from where the hand held it; the hand waits there until the catch.
    const Sample release = sample(seg.start + cur.flight->release_tau, false);
    const Skeleton s = pose_skeleton(release.pose, release.yaw);
    const double u = cur.flight->since;
    out.ball_center = s.ball_in_hand + Vec3(0, kBallLaunchSpeed * u - 0.5 * kGravity * u * u, 0);
    out.ball_spin = 9.0 * u;
  }
  return out;
}

Vec3 Timeline::hem_rest(double t) const {
  const Sample s = sample(t, false);
  const Skeleton sk = pose_skeleton(s.pose, s.yaw);
  return sk.waist + sk.down * kSkirtLength;
}

BodyState Timeline::state(double t) const {
  BodyState st;
  const Sample now = sample(t, true);
  st.pose = now.pose;
  st.yaw = now.yaw;
  st.skeleton = pose_skeleton(now.pose, now.yaw);
  st.extras.breath = 1.0 + 0.03 * std::sin(2 * kPi * t / 3.7);
  st.extras.ball_center = now.ball_center;
  st.extras.ball_spin = now.ball_spin;
  std::array<Vec3, kHemSamples + 2> rest;
  for (int i = 0; i < kHemSamples + 2; ++i) rest[std::size_t(i)] = hem_rest(t - i * kHemStep);
  const double wd = kHemOmega * std::sqrt(1 - kHemZeta * kHemZeta);
  Vec3 e = Vec3::Zero();
  for (int i = 1; i <= kHemSamples; ++i) {
    const double s = i * kHemStep;
    const double g = std::exp(-kHemZeta * kHemOmega * s) * std::sin(wd * s) / wd;
    const Vec3 acc =
        (rest[std::size_t(i - 1)] - 2 * rest[std::size_t(i)] + rest[std::size_t(i + 1)]) /
        (kHemStep * kHemStep);
    e -= g * acc * kHemStep;
  }
  // Mostly sideways: cloth barely stretches along the skirt.
  const Vec3& down = st.skeleton.down;
  e -= 0.8 * e.dot(down) * down;
  if (e.norm() > kHemMaxOffset) e *= kHemMaxOffset / e.norm();
  st.extras.hem_offset = e;
  (void)fps_;
  return st;
}

}  // namespace t3dv::synth
