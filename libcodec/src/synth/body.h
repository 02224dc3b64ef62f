// The synthetic performer: joint-angle pose, forward kinematics (plus two-bone IK for the
// arms), and the implicit-surface primitives placed around the bones.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace t3dv::synth {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// One arm, in the chest frame, mirrored so that +x points away from the body for both arms:
/// the shoulder-to-wrist direction is `down` turned outward by `abduct` degrees (about the
/// forward axis), then forward by `flex` degrees (about the outward axis); `reach` is the
/// shoulder-to-wrist distance (the elbow bends when it is < 0.53 m), toward `pole`.
/// Angles rather than points, so that blended poses swing the arm along arcs.
struct ArmPose {
  float abduct, flex, reach;
  float pole[3];
};

/// One leg, angles in degrees: flex > 0 moves the knee forward, abduct > 0 outward, knee > 0
/// bends it, ankle > 0 lifts the toes.
struct LegPose {
  float hip_flex, hip_abduct, hip_twist, knee, ankle;
};

/// A body pose relative to the heading frame (the timeline adds the heading yaw). Only floats,
/// so that poses blend component-wise (lerp).
struct Pose {
  float pelvis_shift[3];  ///< metres (y: added after grounding)
  float pelvis_pitch, pelvis_roll, pelvis_twist;
  float spine_pitch, spine_roll, spine_twist;
  float chest_pitch;
  float neck_pitch, head_yaw, head_pitch;
  ArmPose arm[2];  ///< 0 = left (+x), 1 = right (-x)
  LegPose leg[2];
  float ball;  ///< 0 = no ball, 1 = ball held in the right hand (radius scale)
};
static_assert(sizeof(Pose) % sizeof(float) == 0);
inline constexpr std::size_t kPoseFloats = sizeof(Pose) / sizeof(float);

/// The standing pose.
Pose rest_pose();
/// a + (b - a) * w, component-wise.
Pose lerp(const Pose& a, const Pose& b, double w);

enum Joint : int {
  kPelvis,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kLShoulder,
  kLElbow,
  kLWrist,
  kLHand,
  kRShoulder,
  kRElbow,
  kRWrist,
  kRHand,
  kLHip,
  kLKnee,
  kLAnkle,
  kLToe,
  kRHip,
  kRKnee,
  kRAnkle,
  kRToe,
  kJointCount
};
const char* joint_name(int joint);

/// Posed skeleton in world coordinates (after heading yaw and grounding).
struct Skeleton {
  std::array<Vec3, kJointCount> joint;
  Mat3 pelvis_frame, spine_frame, chest_frame, head_frame;  ///< columns: right(-x)... see cpp
  std::array<Mat3, 2> thigh_frame, shin_frame, foot_frame;
  std::array<Vec3, 2> elbow_pole;  ///< unit, perpendicular to the upper arm
  std::array<Vec3, 2> heel, toe;   ///< foot primitive end points
  Vec3 waist;                      ///< skirt top centre
  Vec3 down;                       ///< pelvis down axis (unit)
  Vec3 ball_in_hand;               ///< where a held ball's centre is
};

/// Forward kinematics with the heading `yaw` (radians, about +y), feet grounded on y = 0.
Skeleton pose_skeleton(const Pose& pose, double yaw);

/// Body parts: one texture tile each; also the UV chart of the primitive.
enum Part : int {
  kPartPelvis,
  kPartAbdomen,
  kPartChest,
  kPartShoulders,
  kPartNeck,
  kPartHead,
  kPartLUpperArm,
  kPartLForearm,
  kPartLHand,
  kPartRUpperArm,
  kPartRForearm,
  kPartRHand,
  kPartLThigh,
  kPartLShin,
  kPartLFoot,
  kPartRThigh,
  kPartRShin,
  kPartRFoot,
  kPartSkirt,
  kPartBall,
  kPartCount
};

/// One implicit primitive: signed distance (negative inside), 1-Lipschitz.
struct Primitive {
  enum class Kind { kRoundCone, kCappedCone, kSphere } kind = Kind::kRoundCone;
  Vec3 a, b;  ///< axis end points (sphere: a = centre)
  double ra = 0, rb = 0;
  Vec3 flat_dir = Vec3::UnitZ();
  double flat = 1.0;  ///< < 1: squashed along flat_dir by this factor
  Part part = kPartPelvis;
  Vec3 ref = Vec3::UnitZ();  ///< UV chart: angle 0 direction (perpendicular to the axis)
  Vec3 box_min, box_max;     ///< bounds of the solid

  double distance(const Vec3& p) const;
  void finish();  ///< computes the bounds and orthogonalises ref
};

/// Non-rigid extras of one frame.
struct BodyExtras {
  double breath = 1.0;              ///< chest radius scale
  Vec3 hem_offset = Vec3::Zero();   ///< skirt hem displacement from its rest position
  std::optional<Vec3> ball_center;  ///< set: the ball flies free here (else held, if pose.ball)
  double ball_spin = 0.0;           ///< radians, turns the ball's UV chart
};

inline constexpr double kSkirtLength = 0.27;
inline constexpr double kBallRadius = 0.1;

/// The primitives of the posed body.
std::vector<Primitive> body_primitives(const Pose& pose, const Skeleton& skeleton,
                                       const BodyExtras& extras);

}  // namespace t3dv::synth
