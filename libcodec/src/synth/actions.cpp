// Poses of the script's actions. Angles in degrees (see LegPose / ArmPose in body.h); a
// standing foot is kept flat by ankle = knee - hip_flex + pelvis_pitch.
#include "actions.h"

#include <algorithm>
#include <cmath>

#include "rng.h"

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

// The continuous actions. They vary with the capture clock t = params.clock + tau through
// wobble() (a sum of three sines of incommensurate frequencies) and from cycle to cycle (stride,
// beat, jump, punch) through cycle_noise(), so the motion never repeats exactly, as a
// performer's does not. No phase holds a pose.

/// Slow variation in [-1, 1] (periods 2.2 ... 5.8 s); `key` picks the phases.
double wobble(double t, int key) {
  const double k = 2.399963229728653 * key;  // golden angle
  return (std::sin(kTwoPi * 0.173 * t + k) + std::sin(kTwoPi * 0.287 * t + 2 * k) +
          std::sin(kTwoPi * 0.461 * t + 3 * k)) /
         3;
}

/// A value in [-1, 1] per whole cycle, hashed from the cycle, `key` and the action's start on the
/// clock.
double cycle_value(double n, int key, const ActionParams& p) {
  const std::uint64_t salt =
      hash3(std::uint64_t(std::llround(p.clock * 1000.0)), std::uint64_t(key), 0x5c1e);
  return 2 * unit_double(mix64(salt ^ std::uint64_t(std::int64_t(n)))) - 1;
}
/// Smooth per-cycle variation in [-1, 1]: eased from one cycle's value to the next's.
double cycle_noise(double cycles, int key, const ActionParams& p) {
  const double n = std::floor(cycles);
  const double a = cycle_value(n, key, p), b = cycle_value(n + 1, key, p);
  return a + (b - a) * smoothstep(cycles - n);
}

constexpr double kRunPeriod = 0.72;         // seconds per stride
constexpr double kRunYawRate = 0.55;        // rad/s: circles on the spot, like walk
constexpr double kDanceBeat = 0.5;          // seconds per beat (120 bpm)
constexpr double kDanceYawRate = 0.5;       // rad/s
constexpr double kJumpPeriod = 1.15;        // seconds per jump, crouch to crouch
constexpr double kJumpTakeoff = 0.40;       // cycle fraction at take-off
constexpr double kJumpAirtime = 0.32;       // cycle fraction in the air
constexpr double kCrouchPeriod = 2.2;       // seconds per side-to-side weight shift
constexpr double kPunchPeriod = 0.55;       // seconds per punch
constexpr double kSpinRate = kTwoPi / 1.4;  // rad/s

Pose run(double tau, const ActionParams& p) {
  const double t = p.clock + tau;
  Pose q = rest_pose();
  const double phi = kTwoPi * tau * p.speed / kRunPeriod + 0.4 * wobble(t, 1);
  const double cycles = phi / kTwoPi;
  const double stride = 1 + 0.08 * wobble(t, 2) + 0.1 * cycle_noise(cycles, 2, p);
  const double lean = 9 + 2 * wobble(t, 3) + 2 * cycle_noise(cycles, 3, p);
  const double lift = 1 + 0.15 * cycle_noise(cycles + 0.5, 4, p);  // knee lift
  const double swing_arms = 1 + 0.2 * cycle_noise(cycles, 5, p);
  q.pelvis_pitch = float(lean);
  q.spine_pitch = 3;
  q.neck_pitch = float(-0.6 * lean);
  for (int s = 0; s < 2; ++s) {
    const double ph = phi + (s == 0 ? 0.0 : kPi);
    LegPose& leg = q.leg[s];
    leg.hip_flex = float(lean + stride * (10 + 38 * std::sin(ph)));
    const double swing = std::max(0.0, std::cos(ph + 0.4));
    leg.knee = float(16 + lift * 92 * swing * swing);
    flat_foot(leg, lean);
    leg.ankle -= float(14 * std::max(0.0, -std::sin(ph)));  // push-off on the toes
    // Bent arms swing against the legs.
    set_arm(q.arm[s], 14 + 4 * cycle_noise(cycles, 6 + s, p), 18 - 42 * swing_arms * std::sin(ph),
            0.40 + 0.03 * cycle_noise(cycles, 8 + s, p), 0.3, 0, -1);
  }
  const double twist = 1 + 0.25 * cycle_noise(cycles, 10, p);
  q.pelvis_twist = float(8 * twist * std::sin(phi));
  q.spine_twist = float(-13 * twist * std::sin(phi));
  q.pelvis_shift[1] = float(0.035 * stride * std::max(0.0, std::sin(2 * phi - 0.6)));  // flight
  return q;
}

Pose dance(double tau, const ActionParams& p) {
  const double t = p.clock + tau;
  Pose q = rest_pose();
  const double beat = kTwoPi * tau * p.speed / kDanceBeat + 0.5 * wobble(t, 4);
  const double beats = beat / kTwoPi;
  // The knees dip on every beat, some beats deeper.
  const double bounce = (0.5 - 0.5 * std::cos(beat)) * (1 + 0.3 * cycle_noise(beats, 30, p));
  const double sway = std::sin(0.5 * beat);  // side to side over two beats
  q.pelvis_roll = float(7 * sway);
  q.pelvis_shift[0] = float(0.04 * sway);
  q.pelvis_twist = float(10 * std::sin(0.25 * beat + wobble(t, 5)));
  q.spine_roll = float(-5 * sway);
  q.spine_twist = float(14 * std::sin(0.25 * beat + 1.2 + 1.5 * wobble(t, 6)));
  q.chest_pitch = float(4 * bounce);
  q.neck_pitch = float(-6 + 8 * bounce);
  q.head_yaw = float(20 * wobble(t, 7));
  for (int s = 0; s < 2; ++s) {
    const double sx = s == 0 ? 1.0 : -1.0;
    LegPose& leg = q.leg[s];
    // Alternate steps: each foot lifts once every four beats.
    const double lift = std::pow(std::max(0.0, std::sin(0.5 * beat + s * kPi)), 2.0);
    leg.hip_flex = float(10 * bounce + 32 * lift);
    leg.knee = float(6 + 24 * bounce + 52 * lift);
    leg.hip_abduct = float(6 - 5 * sx * sway);
    flat_foot(leg, 0);
    // The arms trace figures of their own, phased apart and drifting with the clock.
    const double abduct = 70 + 60 * std::sin(0.5 * beat + 2.1 * s + 1.3 * wobble(t, 8 + s)) +
                          12 * cycle_noise(beats, 31 + s, p);
    const double flex = 35 + 45 * std::sin(0.375 * beat + 1.4 * s + 1.1 * wobble(t, 10 + s)) +
                        10 * cycle_noise(beats, 33 + s, p);
    set_arm(q.arm[s], abduct, flex, 0.43 + 0.08 * std::sin(beat + s), 0.5, -0.3, -1);
  }
  return q;
}

/// The turn of jump n in the air, radians (up to a third of a turn either way).
double jump_turn(double n, const ActionParams& p) {
  return 0.6 * cycle_value(n, 15, p);
}
double jump_yaw(double tau, const ActionParams& p) {
  const double u = std::max(0.0, tau * p.speed / kJumpPeriod);
  const double n = std::floor(u);
  double yaw = 0;
  for (double k = 0; k < n; ++k) yaw += jump_turn(k, p);
  return yaw + jump_turn(n, p) * smoothstep((u - n - kJumpTakeoff) / kJumpAirtime);
}

Pose jump(double tau, const ActionParams& p) {
  Pose q = rest_pose();
  const double u = std::max(0.0, tau * p.speed / kJumpPeriod);
  const double n = std::floor(u), c = u - n;
  // Every jump its own height, crouch, tuck and arm swing.
  struct {
    double height, depth, tuck, arms, back;
  } const v{0.22 * (1 + 0.35 * cycle_noise(u, 12, p)), 1 + 0.2 * cycle_noise(u, 16, p),
            0.5 + 0.5 * cycle_noise(u, 13, p), 0.5 + 0.5 * cycle_noise(u, 14, p),
            1 + 0.3 * cycle_noise(u, 17, p)};
  // Crouch, spring up, fly, land and absorb into the next crouch (equal at c = 0 and 1).
  const double dip = v.depth * keys(c, {{0.0, 0.35},
                                        {0.25, 1.0},
                                        {kJumpTakeoff - 0.02, 0.0},
                                        {0.75, 0.0},
                                        {0.84, 0.85},
                                        {1.0, 0.35}});
  const double s = (c - kJumpTakeoff) / kJumpAirtime;
  const double air = s > 0 && s < 1 ? std::sin(kPi * s) : 0.0;
  q.pelvis_shift[1] = float(s > 0 && s < 1 ? 4 * v.height * s * (1 - s) : 0.0);
  q.pelvis_pitch = float(22 * dip);
  q.spine_pitch = float(8 * dip);
  q.neck_pitch = float(-16 * dip);
  q.pelvis_shift[2] = float(-0.05 * dip);
  for (int k = 0; k < 2; ++k) {
    LegPose& leg = q.leg[k];
    leg.hip_flex = float(92 * dip + 45 * v.tuck * air);
    leg.knee = float(4 + 100 * dip + 70 * v.tuck * air);
    leg.hip_abduct = float(3 + 6 * air);
    flat_foot(leg, q.pelvis_pitch);
    leg.ankle = float(leg.ankle * (1 - air) - 25 * air);  // toes pointed in the air
    // Arms swing back in the crouch and up through the take-off.
    const double flex = keys(c, {{0.0, -15 * v.back},
                                 {0.25, -45 * v.back},
                                 {kJumpTakeoff, 60 + 90 * v.arms},
                                 {0.72, 40 + 40 * v.arms},
                                 {0.86, -5 * v.back},
                                 {1.0, -15 * v.back}});
    set_arm(q.arm[k], 14 + 20 * air + 6 * cycle_noise(u, 18 + k, p), flex, 0.5, 0.3, 0, -1);
  }
  return q;
}

Pose crouch(double tau, const ActionParams& p) {
  const double t = p.clock + tau;
  Pose q = rest_pose();
  const double phi = kTwoPi * tau * p.speed / kCrouchPeriod + 0.6 * wobble(t, 16);
  const double depth = 0.75 + 0.25 * wobble(t, 17);  // how low
  const double shift = std::sin(phi);                // weight onto the left leg when > 0
  q.pelvis_pitch = float(20 * depth);
  q.spine_pitch = 10;
  q.neck_pitch = -22;
  q.pelvis_roll = float(-6 * shift);
  q.pelvis_shift[0] = float(0.08 * shift);
  q.pelvis_shift[2] = float(-0.05 * depth);
  q.spine_twist = float(12 * std::sin(0.5 * phi + wobble(t, 18)));
  q.head_yaw = float(35 * wobble(t, 19));
  for (int s = 0; s < 2; ++s) {
    const double sx = s == 0 ? 1.0 : -1.0;
    const double w = 0.5 + 0.5 * sx * shift;  // the share of the weight on this leg
    LegPose& leg = q.leg[s];
    // The feet stay planted: the hips abduct against the pelvis's sideways shift.
    leg.hip_abduct = float(16 - 7.6 * sx * shift);
    leg.hip_flex = float(q.pelvis_pitch + depth * (40 + 40 * w));
    leg.knee = float(10 + depth * (55 + 55 * w));
    flat_foot(leg, q.pelvis_pitch);
    set_arm(q.arm[s], 25 + 10 * std::sin(1.3 * phi + s), 55 + 20 * std::sin(0.8 * phi + s * kPi),
            0.38 + 0.05 * std::sin(1.7 * phi + wobble(t, 20 + s)), 0.4, -1, -0.3);
  }
  return q;
}

Pose punch(double tau, const ActionParams& p) {
  const double t = p.clock + tau;
  Pose q = rest_pose();
  const double u = std::max(0.0, tau * p.speed / kPunchPeriod);
  const double n = std::floor(u), c = u - n;
  const int side = int(std::fmod(n, 2.0));  // alternating arms
  // The kind of punch, fixed per punch: uppercut, jab or hook.
  const double kind = cycle_value(n, 22, p);
  const double e = std::pow(std::sin(kPi * std::min(1.0, c / 0.6)), 2.0);  // out and back
  const double bounce = std::sin(kTwoPi * 2.2 * tau * p.speed + wobble(t, 23));
  q.spine_twist = float((side == 1 ? 20 : -20) * e);
  q.pelvis_twist = float((side == 1 ? 8 : -8) * e + 4 * wobble(t, 24));
  q.spine_pitch = 6;
  q.neck_pitch = float(-8 + 5 * cycle_noise(u, 40, p));
  q.head_yaw = float(12 * cycle_noise(u, 41, p));
  q.pelvis_shift[1] = float(0.012 * bounce);
  for (int s = 0; s < 2; ++s) {
    LegPose& leg = q.leg[s];
    leg.hip_flex = float((s == 0 ? 16 : -8) + 6 * bounce + 4 * cycle_noise(u, 42, p));
    leg.knee = float(16 + 8 * bounce + 5 * cycle_noise(u, 43 + s, p));
    leg.hip_abduct = 8;
    flat_foot(leg, 0);
    // Guard, fists by the chin; it moves from punch to punch.
    double abduct = 30 + 8 * cycle_noise(u, 45 + s, p), flex = 45 + 12 * cycle_noise(u, 47 + s, p),
           reach = 0.26 + 0.03 * cycle_noise(u, 49 + s, p);
    if (s == side) {
      const double aim = 6 * cycle_noise(u, 51, p);
      double ta = 12 + aim, tf = 88 - aim, tr = 0.52;  // jab
      if (kind > 0.3) ta = 75, tf = 85, tr = 0.38;     // hook
      if (kind < -0.3) ta = 20, tf = 115, tr = 0.33;   // uppercut
      abduct += (ta - abduct) * e, flex += (tf - flex) * e, reach += (tr - reach) * e;
    }
    set_arm(q.arm[s], abduct + 5 * bounce, flex, reach, 0.6, -1, -0.2);
  }
  return q;
}

double spin_yaw(double tau, const ActionParams& p) {
  // The rate varies with the clock (never backwards: the drift's slope stays below 1).
  return kSpinRate * p.speed * (tau + 0.2 * (wobble(p.clock + tau, 25) - wobble(p.clock, 25)));
}

Pose spin(double tau, const ActionParams& p) {
  const double t = p.clock + tau;
  Pose q = rest_pose();
  const double w = wobble(t, 26);
  for (int s = 0; s < 2; ++s) {
    set_arm(q.arm[s], 80 + 15 * w + 10 * std::sin(kTwoPi * 0.9 * t + s),
            10 + 20 * std::sin(kTwoPi * 0.6 * t + s * kPi), 0.5, 0.3, 0, -1);
  }
  LegPose& free_leg = q.leg[1];  // passé: the free foot at the standing knee
  free_leg.hip_flex = float(45 + 10 * w);
  free_leg.hip_abduct = float(35 + 8 * wobble(t, 27));
  free_leg.knee = float(85 + 10 * w);
  free_leg.ankle = -20;
  LegPose& standing = q.leg[0];
  standing.knee = float(6 + 5 * std::sin(kTwoPi * 0.8 * t));
  flat_foot(standing, 0);
  q.spine_roll = float(4 * wobble(t, 28));
  q.head_yaw = float(15 * std::sin(kTwoPi * 0.7 * t));
  return q;
}
}  // namespace

const ActionInfo& action_info(Action a) {
  static const ActionInfo infos[] = {
      {"stand", true},         {"raise_arms", false},  {"wave", false},   {"walk", false},
      {"squat", false},        {"bow", false},         {"kick", false},   {"turn", false},
      {"hands_on_hips", true}, {"hands_joined", true}, {"ball", false},   {"run", false},
      {"dance", false},        {"jump", false},        {"crouch", false}, {"punch", false},
      {"spin", false},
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
  if (a == Action::kRun) return kRunYawRate * params.speed * duration;
  if (a == Action::kDance) return kDanceYawRate * params.speed * duration;
  if (a == Action::kJump) return jump_yaw(duration, params);
  if (a == Action::kSpin) return spin_yaw(duration, params);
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
    case Action::kRun:
      out.pose = run(tau, params);
      out.yaw = kRunYawRate * params.speed * tau;
      break;
    case Action::kDance:
      out.pose = dance(tau, params);
      out.yaw = kDanceYawRate * params.speed * tau;
      break;
    case Action::kJump:
      out.pose = jump(tau, params);
      out.yaw = jump_yaw(tau, params);
      break;
    case Action::kCrouch:
      out.pose = crouch(tau, params);
      break;
    case Action::kPunch:
      out.pose = punch(tau, params);
      break;
    case Action::kSpin:
      out.pose = spin(tau, params);
      out.yaw = spin_yaw(tau, params);
      break;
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
