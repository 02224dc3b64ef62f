// Poses of the script's actions. Angles in degrees (see LegPose / ArmPose in body.h); a
// standing foot is kept flat by ankle = knee - hip_flex + pelvis_pitch.
#include "actions.h"

#include <algorithm>
#include <cmath>

namespace t3dv::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}
/// 0 -> 1 over `ramp` seconds after the start, back to 0 over the last `ramp` seconds.
double envelope(double tau, double duration, double ramp) {
  ramp = std::min(ramp, duration / 2.5);
  return smoothstep(tau / ramp) * (1 - smoothstep((tau - (duration - ramp)) / ramp));
}
void flat_foot(LegPose& leg, double pelvis_pitch) {
  leg.ankle = float(leg.knee - leg.hip_flex + pelvis_pitch);
}
void set_arm(ArmPose& arm, double abduct, double flex, double reach, double px, double py,
             double pz) {
  arm = ArmPose{float(abduct), float(flex), float(reach), {float(px), float(py), float(pz)}};
}
/// Piecewise cosine interpolation through (time, value) keys, times in [0, 1] ascending.
double keys(double c, std::initializer_list<std::pair<double, double>> k) {
  auto it = k.begin();
  if (c <= it->first) return it->second;
  for (auto next = it + 1; next != k.end(); ++it, ++next) {
    if (c <= next->first) {
      const double w = (c - it->first) / (next->first - it->first);
      return it->second + (next->second - it->second) * (0.5 - 0.5 * std::cos(w * kPi));
    }
  }
  return (k.end() - 1)->second;
}

constexpr double kWalkPeriod = 1.1;    // seconds per stride
constexpr double kWalkYawRate = 0.42;  // rad/s: the performer circles slowly on the spot
constexpr double kSquatPeriod = 2.4;
constexpr double kKickPeriod = 1.6;
constexpr double kBallPeriod = 1.8;
constexpr double kBallRelease = 0.45;  // seconds into each toss cycle
constexpr double kBallFlight = 2 * kBallLaunchSpeed / kGravity;

Pose walk(double tau, const ActionParams& p) {
  Pose q = rest_pose();
  const double phi = kTwoPi * tau * p.speed / kWalkPeriod;
  for (int s = 0; s < 2; ++s) {
    const double ph = phi + (s == 0 ? 0.0 : kPi);
    LegPose& leg = q.leg[s];
    leg.hip_flex = float(24 * std::sin(ph));
    const double swing = std::max(0.0, std::cos(ph + 0.3));
    leg.knee = float(6 + 52 * swing * swing);
    flat_foot(leg, 0);
    leg.ankle += float(8 * std::max(0.0, std::sin(ph + 0.6)));
    // Arms swing against the legs.
    set_arm(q.arm[s], 11, 3 - 22 * std::sin(ph), 0.505, 0.3, 0, -1);
  }
  q.pelvis_twist = float(6 * std::sin(phi));
  q.spine_twist = float(-9 * std::sin(phi));
  q.pelvis_roll = float(3 * std::sin(2 * phi));
  q.pelvis_shift[0] = float(0.015 * std::sin(phi));
  q.spine_pitch = 4;
  return q;
}

Pose squat(double tau, const ActionParams& p) {
  Pose q = rest_pose();
  const double s = 0.5 - 0.5 * std::cos(kTwoPi * tau * p.speed / kSquatPeriod);
  q.pelvis_pitch = float(18 * s);
  q.spine_pitch = float(14 * s);
  q.neck_pitch = float(-20 * s);
  for (int k = 0; k < 2; ++k) {
    LegPose& leg = q.leg[k];
    leg.hip_flex = float(18 * s + 88 * s);
    leg.hip_abduct = float(2 + 12 * s);
    leg.knee = float(3 + 112 * s);
    flat_foot(leg, q.pelvis_pitch);
    set_arm(q.arm[k], 11 - 6 * s, 3 + 82 * s - 14 * s, 0.515, 0.3 + 0.2 * s, -0.8 * s,
            -1 + 0.8 * s);
  }
  q.pelvis_shift[2] = float(-0.06 * s);
  return q;
}

Pose bow(double tau, double duration) {
  Pose q = rest_pose();
  const double b = envelope(tau, duration, 0.9);
  q.pelvis_pitch = float(28 * b);
  q.spine_pitch = float(30 * b);
  q.chest_pitch = float(10 * b);
  q.neck_pitch = float(12 * b);
  q.pelvis_shift[2] = float(-0.10 * b);
  for (int k = 0; k < 2; ++k) {
    q.leg[k].hip_flex = q.pelvis_pitch;
    flat_foot(q.leg[k], q.pelvis_pitch);
    set_arm(q.arm[k], 11 - 8 * b, 3 + 30 * b, 0.515, 0.3, 0, -1);
  }
  return q;
}

Pose kick(double tau, const ActionParams& p) {
  Pose q = rest_pose();
  const double c = std::fmod(tau * p.speed / kKickPeriod, 1.0);
  LegPose& k = q.leg[1];
  k.hip_flex = float(keys(c, {{0.0, 0}, {0.3, 58}, {0.45, 78}, {0.65, 55}, {0.85, 0}, {1.0, 0}}));
  k.knee = float(keys(c, {{0.0, 3}, {0.3, 95}, {0.45, 8}, {0.65, 80}, {0.85, 3}, {1.0, 3}}));
  k.ankle = float(keys(c, {{0.0, -3}, {0.3, -25}, {0.45, -35}, {0.85, -3}, {1.0, -3}}));
  LegPose& st = q.leg[0];
  st.knee = float(3 + 10 * std::sin(kPi * c));
  st.hip_flex = float(5 * std::sin(kPi * c));
  const double lean = keys(c, {{0.0, 0}, {0.45, -12}, {0.85, 0}, {1.0, 0}});
  q.pelvis_pitch = float(lean);
  q.spine_pitch = float(4);
  flat_foot(st, q.pelvis_pitch);
  k.hip_flex = float(k.hip_flex - lean);
  for (int s = 0; s < 2; ++s) set_arm(q.arm[s], 48, 15, 0.5, 0.2, -1, -0.5);
  return q;
}

Pose turn(double tau, double duration, const ActionParams& p) {
  Pose q = rest_pose();
  const double e = envelope(tau, duration, 0.3);
  const double phi = kTwoPi * tau * p.speed / 0.8;
  for (int s = 0; s < 2; ++s) {
    const double lift = e * std::max(0.0, std::sin(phi + (s == 0 ? 0.0 : kPi)));
    q.leg[s].hip_flex = float(18 * lift);
    q.leg[s].knee = float(3 + 34 * lift);
    flat_foot(q.leg[s], 0);
    set_arm(q.arm[s], 16, 10, 0.48, 0.3, -0.3, -1);
  }
  q.head_yaw = float(15 * e);
  return q;
}

Pose ball_pose(double tau, const ActionParams& p) {
  Pose q = rest_pose();
  const double c = std::fmod(tau * p.speed, kBallPeriod);
  // The hand dips before the release and absorbs the catch; it is at the same place at
  // release and catch, where the ball's flight starts and ends.
  double dip = 0;
  if (c < kBallRelease) dip = -std::sin(kPi * c / kBallRelease);
  if (c > kBallRelease + kBallFlight) {
    dip = -0.7 * std::sin(kPi * (c - kBallRelease - kBallFlight) /
                          (kBallPeriod - kBallRelease - kBallFlight));
  }
  set_arm(q.arm[1], -11.5, 55.5 - 14 * dip, 0.40, 0.3, -1, -0.2);
  set_arm(q.arm[0], 20, 15, 0.5, 0.3, -0.4, -1);
  q.neck_pitch = -8;
  q.ball = 1;
  return q;
}

}  // namespace

const ActionInfo& action_info(Action a) {
  static const ActionInfo infos[] = {
      {"stand", true},         {"raise_arms", false},  {"wave", false}, {"walk", false},
      {"squat", false},        {"bow", false},         {"kick", false}, {"turn", false},
      {"hands_on_hips", true}, {"hands_joined", true}, {"ball", false},
  };
  static_assert(sizeof infos / sizeof infos[0] == std::size_t(Action::kCount));
  return infos[int(a)];
}

std::optional<Action> action_by_name(const std::string& name) {
  for (int i = 0; i < int(Action::kCount); ++i) {
    if (name == action_info(Action(i)).name) return Action(i);
  }
  return std::nullopt;
}

std::vector<std::string> action_names() {
  std::vector<std::string> out;
  for (int i = 0; i < int(Action::kCount); ++i) out.emplace_back(action_info(Action(i)).name);
  return out;
}

double action_total_yaw(Action a, const ActionParams& params, double duration) {
  if (a == Action::kWalk) return kWalkYawRate * params.speed * duration;
  if (a == Action::kTurn) return kPi;
  return 0;
}

ActionSample sample_action(Action a, const ActionParams& params, double tau, double duration) {
  ActionSample out;
  out.pose = rest_pose();
  switch (a) {
    case Action::kStand:
    case Action::kCount:
      break;
    case Action::kRaiseArms: {
      const double r = smoothstep((tau - params.blend * 0.5) / 0.9);
      const double stretch = 0.01 * std::sin(kTwoPi * tau * params.speed / 2.0);
      for (int s = 0; s < 2; ++s) {
        set_arm(out.pose.arm[s], 11 + 157 * r, 3 - 3 * r, 0.505 + stretch * r, 0.3 + 0.7 * r, 0,
                -1 + 0.8 * r);
      }
      out.pose.neck_pitch = float(-10 * r);
      break;
    }
    case Action::kWave: {
      const double w = std::sin(kTwoPi * 1.6 * tau * params.speed);
      set_arm(out.pose.arm[1], 132 + 12 * w, -15, 0.433, 0.3, -1, -0.3);
      out.pose.head_yaw = -10;
      out.pose.spine_roll = float(3 * w);
      break;
    }
    case Action::kWalk:
      out.pose = walk(tau, params);
      out.yaw = kWalkYawRate * params.speed * tau;
      break;
    case Action::kSquat:
      out.pose = squat(tau, params);
      break;
    case Action::kBow:
      out.pose = bow(tau, duration);
      break;
    case Action::kKick:
      out.pose = kick(tau, params);
      break;
    case Action::kTurn:
      out.pose = turn(tau, duration, params);
      out.yaw = kPi * smoothstep(tau / duration);
      break;
    case Action::kHandsOnHips:
      for (int s = 0; s < 2; ++s) set_arm(out.pose.arm[s], -3.4, -1.4, 0.421, 1, 0, -0.3);
      out.pose.leg[0].hip_abduct = out.pose.leg[1].hip_abduct = 5;
      break;
    case Action::kHandsJoined:
      for (int s = 0; s < 2; ++s) set_arm(out.pose.arm[s], 200, -7, 0.494, 1, 0.3, 0);
      out.pose.neck_pitch = -5;
      break;
    case Action::kBall: {
      out.pose = ball_pose(tau, params);
      // A toss flies only when it is caught before the action ends and starts after the blend.
      const double period = kBallPeriod / params.speed;
      const double cycle = std::floor(tau / period);
      const double release = cycle * period + kBallRelease / params.speed;
      const double since = (tau - release) * params.speed;
      if (since > 0 && since < kBallFlight && release > params.blend + 0.02 &&
          release + kBallFlight / params.speed < duration - 0.05) {
        out.flight = BallFlight{release, since};
      }
      break;
    }
  }
  if (params.amplitude != 1.0) {
    const Pose rest = rest_pose();
    const float ball = out.pose.ball;
    out.pose = lerp(rest, out.pose, params.amplitude);
    out.pose.ball = ball;
  }
  return out;
}

}  // namespace t3dv::synth
