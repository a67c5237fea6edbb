// Lanes: the exact solver works on kLanes contacts at once, one per lane of a small
// Eigen array, so that the per-contact arithmetic runs in SIMD registers. Internal to gfo
// (public only so that solver objects can hold lanes inline).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace handsim::gfo::detail {

// Two doubles fill an SSE2 register, the x86-64 baseline. Four lanes (two registers)
// were slower: against the one-contact-at-a-time solver, in one scratch binary, the
// same code took 0.72-0.79 of its time on the paper's Example 1 with four lanes and
// 0.66-0.70 with two (medians of three and of two runs).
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
