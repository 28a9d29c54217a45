// The kinds of check a manoeuvre's validators run, so that two routes' verdicts can be compared check
// by check (which one fired, in which phase), not only phase by phase.
#pragma once

#include <string>

namespace spingrasp {

enum class CheckKind {
  kJointPosition,     ///< joint inside its (reduced) range
  kJointSpeed,        ///< |theta_dot| within the speed limit
  kJointAcceleration, ///< rate change between consecutive samples inside a phase
  kBoundaryRate,      ///< the same across a phase boundary
  kJointTorque,       ///< |tau| within the URDF's effort limit
  kDistance,          ///< a pair's signed distance against its margin
  kPreGraspPose,      ///< pose at the end of the approach
  kGraspPose,         ///< pose at the grasp
  kMissingSample,     ///< no sample where a pose must be checked
  kBaseTurn,          ///< the base's attitude budget
  kGripperWrench,     ///< force and torque on the held Target
  kRest,              ///< at rest at theta_2+ at the end of the stabilisation
  kMomentum,          ///< momentum conservation of a route (drift, or the gap between two routes)
  kServicerBox,       ///< phase 0: mating point inside the scenario's box
  kServicerSpeed,     ///< phase 0: peak speed
  kServicerDistance,  ///< phase 0: sampled distances with the sampling bound
};

inline const char* ToString(CheckKind k) {
  switch (k) {
    case CheckKind::kJointPosition: return "joint position";
    case CheckKind::kJointSpeed: return "joint speed";
    case CheckKind::kJointAcceleration: return "joint acceleration";
    case CheckKind::kBoundaryRate: return "boundary rate";
    case CheckKind::kJointTorque: return "joint torque";
    case CheckKind::kDistance: return "distance";
    case CheckKind::kPreGraspPose: return "pre-grasp pose";
    case CheckKind::kGraspPose: return "grasp pose";
    case CheckKind::kMissingSample: return "missing sample";
    case CheckKind::kBaseTurn: return "base turn";
    case CheckKind::kGripperWrench: return "gripper wrench";
    case CheckKind::kRest: return "rest at the end";
    case CheckKind::kMomentum: return "momentum";
    case CheckKind::kServicerBox: return "servicer box";
    case CheckKind::kServicerSpeed: return "servicer speed";
    case CheckKind::kServicerDistance: return "servicer distance";
  }
  return "?";
}

/// One fired check: its kind and the phase it fails (1 approach, 2 tracking, 3 stabilisation; a
/// phase-0 failure fails the approach it leads to).
struct FiredCheck {
  int phase = 0;
  CheckKind kind = CheckKind::kJointPosition;
  bool operator<(const FiredCheck& o) const { return phase != o.phase ? phase < o.phase : kind < o.kind; }
  bool operator==(const FiredCheck& o) const { return phase == o.phase && kind == o.kind; }
  std::string ToString() const {
    static const char* names[] = {"phase 0", "approach", "tracking", "stabilisation"};
    return std::string(names[phase >= 0 && phase <= 3 ? phase : 0]) + ": " + spingrasp::ToString(kind);
  }
};

}  // namespace spingrasp
