// The actions of the motion script: each is a pose as a function of the time since the action
// started (plus its duration, so that one-shot actions can return to rest).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "body.h"

namespace t3dv::synth {

enum class Action {
  kStand,
  kRaiseArms,
  kWave,
  kWalk,
  kSquat,
  kBow,
  kKick,
  kTurn,
  kHandsOnHips,
  kHandsJoined,
  kBall,
  // Continuous, fast actions (no held phase; their variation follows the capture clock).
  kRun,
  kDance,
  kJump,
  kCrouch,
  kPunch,
  kSpin,
  kCount
};

struct ActionParams {
  double speed = 1.0;      ///< rate of cyclic motion
  double amplitude = 1.0;  ///< departure from the rest pose
  double blend = 0.4;      ///< cross-fade from the previous action, seconds
  /// Where the action starts on the capture clock, seconds (set by layout_script, not by the
  /// script). The continuous actions (run ... spin) vary their strides, beats and punches with
  /// the capture time (clock + tau), so that no two cycles, and no two plays of one action, are
  /// the same; the other actions ignore it.
  double clock = 0.0;
};

struct ActionInfo {
  const char* name;
  bool hold;  ///< a static pose
};
const ActionInfo& action_info(Action a);
std::optional<Action> action_by_name(const std::string& name);
std::vector<std::string> action_names();

/// The ball's free flight at some time: released at `release_tau` (action time) from the
/// hand, `since` seconds ago.
struct BallFlight {
  double release_tau = 0;
  double since = 0;
};

/// What an action does at action time `tau` (seconds since it started; may exceed `duration`).
struct ActionSample {
  Pose pose;
  double yaw = 0;                    ///< heading change since the action started, radians
  std::optional<BallFlight> flight;  ///< the ball is in the air
};
ActionSample sample_action(Action a, const ActionParams& params, double tau, double duration);

/// Heading change over the whole action (so the next one starts where this one ended).
double action_total_yaw(Action a, const ActionParams& params, double duration);

/// Upward launch speed of the ball (m/s) and gravity: the flight returns to the hand.
inline constexpr double kBallLaunchSpeed = 3.1;
inline constexpr double kGravity = 9.81;

}  // namespace t3dv::synth
