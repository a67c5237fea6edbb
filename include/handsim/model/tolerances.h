// The tolerances of comparisons that rounding must not decide, in one place for every
// layer above gfo. Each is far above the rounding of the sums it guards and far below
// anything physical. gfo and render depend on no other layer: gfo's solvers' tolerances
// are named in its own headers (gfo/exact_solver.h, sigma_solver.h, grasp_matrix.h),
// render's in src/render/backend.h; the numerical
// parameters of one algorithm (a damping, a regularisation, a contact's sliding speed)
// are named beside it with their reasons.
#pragma once

namespace handsim::model {

// s: two times closer than this are the same instant. A run's times are sums of periods
// and steps, so an event, frame or snapshot time that a file gives as a multiple of the
// period can come out a few ulps off it.
inline constexpr double kTimeTolerance = 1e-9;
// Of a count taken as a quotient (t / period, yaw / step): a quotient within this of a
// whole number is that number.
inline constexpr double kCountTolerance = 1e-9;
// m: two lengths closer than this are equal (a contact on a face's edge, two tips'
// gap).
inline constexpr double kLengthTolerance = 1e-9;
// m, rad: the rounding of a length or an angle computed from others (a unit vector's
// component is an angle's sine); below it, zero.
inline constexpr double kLengthRounding = 1e-12;
inline constexpr double kAngleRounding = 1e-12;
// Two unit vectors closer than this are one direction.
inline constexpr double kDirectionTolerance = 1e-9;
// Two unit vectors whose sum is shorter than this are opposite: their mean has no
// direction.
inline constexpr double kOppositeDirections = 1e-6;
// A vector given as an axis or a direction (a joint's axis, a camera's view) shorter
// than this has none.
inline constexpr double kMinAxisNorm = 1e-9;
// N: a force below this is none; kForceRounding: the rounding of a force computed from
// others (a difference of two bounds), below which it is zero.
inline constexpr double kForceTolerance = 1e-9;
inline constexpr double kForceRounding = 1e-12;
// Of a quantity against its own scale (an area against size^2, a volume against size^3,
// a value against the larger of 1 and its magnitude): within kRelativeTolerance, equal;
// below kRelativeRounding, zero.
inline constexpr double kRelativeTolerance = 1e-9;
inline constexpr double kRelativeRounding = 1e-12;

}  // namespace handsim::model
