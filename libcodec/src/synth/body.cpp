// Skeleton, forward kinematics and the implicit primitives of the synthetic performer.
// Proportions follow an adult of about 1.72 m; all lengths in metres.
#include "body.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace t3dv::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) {
  return deg * kPi / 180.0;
}
Mat3 rot_x(double deg) {
  return Eigen::AngleAxisd(rad(deg), Vec3::UnitX()).toRotationMatrix();
}
Mat3 rot_y(double deg) {
  return Eigen::AngleAxisd(rad(deg), Vec3::UnitY()).toRotationMatrix();
}
Mat3 rot_z(double deg) {
  return Eigen::AngleAxisd(rad(deg), Vec3::UnitZ()).toRotationMatrix();
}

constexpr double kUpperArm = 0.28, kForearm = 0.25, kHandLength = 0.085;
constexpr double kThigh = 0.42, kShin = 0.40;
constexpr double kHeelRadius = 0.045, kToeRadius = 0.03;

// Exact signed distance of the convex hull of two spheres (Inigo Quilez's "round cone").
double round_cone(const Vec3& p, const Vec3& a, const Vec3& b, double r1, double r2) {
  const Vec3 ba = b - a;
  const double l2 = ba.squaredNorm();
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Vec3 pa = p - a;
  const double y = pa.dot(ba);
  const double z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm();
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
  if ((z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if ((y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(std::max(0.0, x2 * a2 * il2)) + y * rr) * il2 - r1;
}

// Exact signed distance of a capped cone (a frustum with flat ends), after Quilez.
double capped_cone(const Vec3& p, const Vec3& a, const Vec3& b, double ra, double rb) {
  const double rba = rb - ra;
  const double baba = (b - a).squaredNorm();
  const double papa = (p - a).squaredNorm();
  const double paba = (p - a).dot(b - a) / baba;
  const double x = std::sqrt(std::max(0.0, papa - paba * paba * baba));
  const double cax = std::max(0.0, x - (paba < 0.5 ? ra : rb));
  const double cay = std::abs(paba - 0.5) - 0.5;
  const double k = rba * rba + baba;
  const double f = std::clamp((rba * (x - ra) + paba * baba) / k, 0.0, 1.0);
  const double cbx = x - ra - f * rba;
  const double cby = paba - f;
  const double s = (cbx < 0.0 && cay < 0.0) ? -1.0 : 1.0;
  return s * std::sqrt(std::min(cax * cax + cay * cay * baba, cbx * cbx + cby * cby * baba));
}

struct ArmResult {
  Vec3 elbow, wrist, hand, pole, dir;
};

// Two-bone IK in the plane of shoulder, target and pole: contact poses (hands on hips, hands
// joined, holding a ball) stay exact whatever the torso does.
ArmResult solve_arm(const Vec3& shoulder, const Mat3& chest, const ArmPose& arm, double side) {
  auto mirror = [side](const float* f) { return Vec3(side * f[0], f[1], f[2]); };
  const double ab = rad(arm.abduct), fl = rad(arm.flex);
  const Vec3 local(side * std::sin(ab), -std::cos(ab) * std::cos(fl), std::cos(ab) * std::sin(fl));
  Vec3 to = chest * (local * double(arm.reach));
  double d = to.norm();
  const Vec3 u = d > 1e-9 ? Vec3(to / d) : Vec3(-chest.col(1));
  d = std::clamp(d, 0.08, kUpperArm + kForearm - 1e-3);
  Vec3 w = chest * mirror(arm.pole);
  w -= w.dot(u) * u;
  if (w.norm() < 1e-6) {
    w = chest.col(2) * -1.0;
    w -= w.dot(u) * u;
    if (w.norm() < 1e-6) w = chest.col(0) * side - (chest.col(0) * side).dot(u) * u;
  }
  w.normalize();
  const double ca = std::clamp(
      (kUpperArm * kUpperArm + d * d - kForearm * kForearm) / (2 * kUpperArm * d), -1.0, 1.0);
  const double sa = std::sqrt(std::max(0.0, 1 - ca * ca));
  ArmResult r;
  r.elbow = shoulder + kUpperArm * (ca * u + sa * w);
  r.wrist = shoulder + d * u;
  r.dir = (r.wrist - r.elbow).normalized();
  r.hand = r.wrist + kHandLength * r.dir;
  r.pole = w;
  return r;
}

}  // namespace

Pose rest_pose() {
  Pose p{};
  for (int s = 0; s < 2; ++s) {
    p.arm[s] = ArmPose{11.0f, 3.0f, 0.515f, {0.3f, 0.0f, -1.0f}};
    p.leg[s] = LegPose{0.0f, 2.0f, 0.0f, 3.0f, -3.0f};
  }
  return p;
}

Pose lerp(const Pose& a, const Pose& b, double w) {
  float fa[kPoseFloats], fb[kPoseFloats];
  std::memcpy(fa, &a, sizeof a);
  std::memcpy(fb, &b, sizeof b);
  for (std::size_t i = 0; i < kPoseFloats; ++i) fa[i] = float(fa[i] + (fb[i] - fa[i]) * w);
  Pose r;
  std::memcpy(&r, fa, sizeof r);
  return r;
}

const char* joint_name(int joint) {
  static const char* const names[kJointCount] = {
      "pelvis",     "spine",       "chest",     "neck",           "head",        "left_shoulder",
      "left_elbow", "left_wrist",  "left_hand", "right_shoulder", "right_elbow", "right_wrist",
      "right_hand", "left_hip",    "left_knee", "left_ankle",     "left_toe",    "right_hip",
      "right_knee", "right_ankle", "right_toe"};
  return names[joint];
}

Skeleton pose_skeleton(const Pose& pose, double yaw) {
  Skeleton s;
  const Mat3 heading = Eigen::AngleAxisd(yaw, Vec3::UnitY()).toRotationMatrix();
  const Mat3 rp =
      heading * rot_x(pose.pelvis_pitch) * rot_z(pose.pelvis_roll) * rot_y(pose.pelvis_twist);
  const Mat3 rs = rp * rot_x(pose.spine_pitch) * rot_z(pose.spine_roll) * rot_y(pose.spine_twist);
  const Mat3 rc = rs * rot_x(pose.chest_pitch);
  const Mat3 rh = rc * rot_x(pose.neck_pitch) * rot_y(pose.head_yaw) * rot_x(pose.head_pitch);
  s.pelvis_frame = rp;
  s.spine_frame = rs;
  s.chest_frame = rc;
  s.head_frame = rh;
  auto& j = s.joint;
  j[kPelvis] = heading * Vec3(pose.pelvis_shift[0], 0.95, pose.pelvis_shift[2]);
  j[kSpine] = j[kPelvis] + rp * Vec3(0, 0.14, 0);
  j[kChest] = j[kSpine] + rs * Vec3(0, 0.20, 0);
  j[kNeck] = j[kChest] + rc * Vec3(0, 0.19, 0);
  j[kHead] = j[kNeck] + rh * Vec3(0, 0.13, 0);
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const LegPose& leg = pose.leg[side];
    const int hip = side == 0 ? kLHip : kRHip;
    j[hip] = j[kPelvis] + rp * Vec3(sx * 0.095, -0.05, 0);
    const Mat3 rt =
        rp * rot_y(sx * leg.hip_twist) * rot_z(sx * leg.hip_abduct) * rot_x(-leg.hip_flex);
    const Mat3 rk = rt * rot_x(leg.knee);
    const Mat3 rf = rk * rot_x(-leg.ankle);
    s.thigh_frame[side] = rt;
    s.shin_frame[side] = rk;
    s.foot_frame[side] = rf;
    j[hip + 1] = j[hip] + rt * Vec3(0, -kThigh, 0);
    j[hip + 2] = j[hip + 1] + rk * Vec3(0, -kShin, 0);
    s.heel[side] = j[hip + 2] + rf * Vec3(0, -0.035, -0.035);
    s.toe[side] = j[hip + 2] + rf * Vec3(0, -0.05, 0.15);
    j[hip + 3] = s.toe[side];
  }
  // Grounding: the lowest point of either foot rests on y = 0 (a round cone's lowest point is
  // the lowest point of one of its end spheres).
  double ground = 1e9;
  for (int side = 0; side < 2; ++side) {
    ground = std::min({ground, s.heel[side].y() - kHeelRadius, s.toe[side].y() - kToeRadius});
  }
  const Vec3 lift(0, pose.pelvis_shift[1] - ground, 0);
  for (int side = 0; side < 2; ++side) {
    s.heel[side] += lift;
    s.toe[side] += lift;
  }
  for (int i = 0; i < kLShoulder; ++i) j[i] += lift;
  for (int i = kLHip; i < kJointCount; ++i) j[i] += lift;
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int sh = side == 0 ? kLShoulder : kRShoulder;
    j[sh] = j[kChest] + rc * Vec3(sx * 0.185, 0.135, 0);
    const ArmResult arm = solve_arm(j[sh], rc, pose.arm[side], sx);
    j[sh + 1] = arm.elbow;
    j[sh + 2] = arm.wrist;
    j[sh + 3] = arm.hand;
    s.elbow_pole[side] = arm.pole;
    if (side == 1) {
      s.ball_in_hand = arm.wrist + arm.dir * 0.045 + Vec3(0, 0.03 + kBallRadius - 0.012, 0);
    }
  }
  s.waist = j[kPelvis] + rp * Vec3(0, 0.03, 0);
  s.down = -rp.col(1);
  return s;
}

void Primitive::finish() {
  ref -= ref.dot((b - a).normalized()) * (b - a).normalized();
  if (kind == Kind::kSphere || ref.norm() < 1e-9) {
    if (kind != Kind::kSphere) {
      const Vec3 axis = (b - a).normalized();
      ref = std::abs(axis.x()) < 0.9 ? Vec3(Vec3::UnitX() - axis.x() * axis)
                                     : Vec3(Vec3::UnitY() - axis.y() * axis);
    }
  }
  ref.normalize();
  const Vec3 ea = Vec3::Constant(ra), eb = Vec3::Constant(rb);
  box_min = (a - ea).cwiseMin(b - eb);
  box_max = (a + ea).cwiseMax(b + eb);
}

double Primitive::distance(const Vec3& p) const {
  switch (kind) {
    case Kind::kSphere:
      return (p - a).norm() - ra;
    case Kind::kCappedCone:
      return capped_cone(p, a, b, ra, rb);
    case Kind::kRoundCone:
      break;
  }
  if (flat == 1.0) return round_cone(p, a, b, ra, rb);
  // Squash along flat_dir: distances in the stretched space, scaled back by `flat`, stay
  // 1-Lipschitz (needed by the mesher's narrow band) and keep the zero set exact.
  const double stretch = 1.0 / flat - 1.0;
  const Vec3 q = p + stretch * (p - a).dot(flat_dir) * flat_dir;
  const Vec3 bq = b + stretch * (b - a).dot(flat_dir) * flat_dir;
  return flat * round_cone(q, a, bq, ra, rb);
}

std::vector<Primitive> body_primitives(const Pose& pose, const Skeleton& s,
                                       const BodyExtras& extras) {
  std::vector<Primitive> out;
  out.reserve(kPartCount + 2);
  auto add = [&](Part part, const Vec3& a, const Vec3& b, double ra, double rb, const Vec3& ref,
                 double flat = 1.0, const Vec3& flat_dir = Vec3::UnitZ()) {
    Primitive p;
    p.part = part;
    p.a = a;
    p.b = b;
    p.ra = ra;
    p.rb = rb;
    p.ref = ref;
    p.flat = flat;
    p.flat_dir = flat_dir.normalized();
    p.finish();
    out.push_back(p);
  };
  const auto& j = s.joint;
  const Mat3& rp = s.pelvis_frame;
  const Mat3& rs = s.spine_frame;
  const Mat3& rc = s.chest_frame;
  const Mat3& rh = s.head_frame;
  add(kPartPelvis, j[kPelvis] + rp * Vec3(0, -0.05, 0), j[kSpine], 0.150, 0.130, rp.col(2), 0.68,
      rp.col(2));
  add(kPartAbdomen, j[kSpine], j[kChest], 0.130, 0.140, rs.col(2), 0.66, rs.col(2));
  add(kPartChest, j[kChest], j[kChest] + rc * Vec3(0, 0.07, 0), 0.150 * extras.breath,
      0.125 * extras.breath, rc.col(2), 0.64, rc.col(2));
  add(kPartShoulders, j[kLShoulder], j[kRShoulder], 0.056, 0.056, rc.col(2), 0.8, rc.col(2));
  add(kPartNeck, j[kNeck] + rc * Vec3(0, -0.04, 0), j[kNeck] + rh * Vec3(0, 0.07, 0), 0.055, 0.050,
      rh.col(2));
  add(kPartHead, j[kHead] + rh * Vec3(0, -0.035, 0), j[kHead] + rh * Vec3(0, 0.03, 0), 0.090, 0.088,
      rh.col(2), 0.86, rh.col(0));
  add(kPartHead, j[kHead] + rh * Vec3(0, -0.02, 0.03), j[kHead] + rh * Vec3(0, -0.075, 0.055),
      0.060, 0.038, rh.col(2));
  for (int side = 0; side < 2; ++side) {
    const int sh = side == 0 ? kLShoulder : kRShoulder;
    const int part0 = side == 0 ? kPartLUpperArm : kPartRUpperArm;
    const Vec3& pole = s.elbow_pole[side];
    add(Part(part0), j[sh], j[sh + 1], 0.052, 0.042, pole);
    add(Part(part0 + 1), j[sh + 1], j[sh + 2], 0.040, 0.029, pole);
    add(Part(part0 + 2), j[sh + 2], j[sh + 3], 0.032, 0.026, pole);
  }
  for (int side = 0; side < 2; ++side) {
    const int hip = side == 0 ? kLHip : kRHip;
    const int part0 = side == 0 ? kPartLThigh : kPartRThigh;
    add(Part(part0), j[hip], j[hip + 1], 0.085, 0.056, s.thigh_frame[side].col(2));
    add(Part(part0 + 1), j[hip + 1], j[hip + 2], 0.054, 0.037, s.shin_frame[side].col(2));
    add(Part(part0 + 2), s.heel[side], s.toe[side], kHeelRadius, kToeRadius,
        s.foot_frame[side].col(1));
  }
  {
    Primitive skirt;
    skirt.kind = Primitive::Kind::kCappedCone;
    skirt.part = kPartSkirt;
    skirt.a = s.waist;
    skirt.b = s.waist + s.down * kSkirtLength + extras.hem_offset;
    skirt.ra = 0.125;
    skirt.rb = 0.195;
    skirt.ref = rp.col(2);
    skirt.finish();
    out.push_back(skirt);
  }
  if (pose.ball > 0.05f) {
    Primitive ball;
    ball.kind = Primitive::Kind::kSphere;
    ball.part = kPartBall;
    ball.a = ball.b = extras.ball_center ? *extras.ball_center : s.ball_in_hand;
    ball.ra = ball.rb = kBallRadius * std::min(1.0f, pose.ball);
    // The chart's axis spins with the ball (b is only used as the chart pole direction).
    const Vec3 axis(std::sin(extras.ball_spin), std::cos(extras.ball_spin), 0);
    ball.b = ball.a + axis * ball.ra;
    ball.ref = Vec3(std::cos(extras.ball_spin), -std::sin(extras.ball_spin), 0.3);
    ball.finish();
    out.push_back(ball);
  }
  return out;
}

}  // namespace t3dv::synth
