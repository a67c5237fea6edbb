// Lanes: the exact solver works on kLanes contacts at once, one per lane of a small
// Eigen array, so that the per-contact arithmetic runs in SIMD registers. Internal to gfo
// (public only so that solver objects can hold lanes inline).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace handsim::gfo::detail {

// Two doubles fill an SSE2 register, the x86-64 baseline. Two lanes rather than four
// (two registers): the per-contact work is short, and four lanes pad small grasps more
// than they gain.
inline constexpr int kLanes = 2;
using Lane = Eigen::Array<double, kLanes, 1>;

// Packs of kLanes that hold m contacts.
constexpr int num_packs(int m) { return (m + kLanes - 1) / kLanes; }

// The scalar and lane forms of what generic small-matrix code needs.
inline bool all_positive(double v) { return v > 0; }
inline bool all_positive(const Lane& v) { return (v > 0).all(); }
inline double sqrt_of(double v) { return std::sqrt(v); }
inline Lane sqrt_of(const Lane& v) { return v.sqrt(); }

}  // namespace handsim::gfo::detail
