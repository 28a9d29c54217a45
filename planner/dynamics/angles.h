// The one pi of the planner, and the degree/radian factors every interface converts with (angles
// are radians inside the planner, degrees at its edges: scenario files, keys, reports).
#pragma once

namespace spingrasp {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace spingrasp
