// The approach layout's parameter count (JointSplineLayout::Approach, joint_spline_layout.h) from its
// sizes alone, for code that must know p1's length without building a layout or a problem (and its
// collision world): the coordinator checking every result, the daemon checking stored entries.
// Per joint: the final position and the interior control points (joint_spline_layout.h, "Parameter
// vector layout"); services_plan_codec_test (P1Size) pins it to the approach problem's num_spline_parameters().
#pragma once

namespace spingrasp {

inline int ApproachSplineParameterCount(int num_joints, int num_interior) { return num_joints * (1 + num_interior); }

}  // namespace spingrasp
