// The tolerances of comparisons that rounding must not decide, in one place. Each is far
// above the rounding of the sums it guards and far below anything physical.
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
// m, rad: the rounding of a length or an angle computed from others; below it, zero.
inline constexpr double kLengthRounding = 1e-12;
inline constexpr double kAngleRounding = 1e-12;
// Two unit vectors closer than this are one direction.
inline constexpr double kDirectionTolerance = 1e-9;

}  // namespace handsim::model
