// The two worked examples of the IROS 2005 paper (Example 1's wrench has a moment of 2 N m
// about y).
#pragma once

#include <vector>

#include "handsim/gfo/contact.h"

namespace handsim::gfo::testing {

inline std::vector<Contact> example1_contacts() {
  const double mu = 0.6;
  return {
      {{-0.5, -0.5, -1}, {0, 0, 1}, mu, 1.0},
      {{0, -1, -0.5}, {0, 1, 0}, mu, 1.0},
      {{1, -0.5, 0}, {-1, 0, 0}, mu, 1.0},
      {{-1, 0.5, 0.5}, {1, 0, 0}, mu, 1.0},
  };
}
inline Vector6d example1_wrench() { return (Vector6d() << 0, 0, 9.81, 0, 2, 0).finished(); }

inline std::vector<Contact> example2_contacts() {
  const double mu = 0.5, mut = 0.5;
  return {
      {{-1, 2, 0}, {1, 0, 0}, mu, mut},
      {{-1, -2, 0}, {1, 0, 0}, mu, mut},
      {{1, 1, 0}, {-1, 0, 0}, mu, mut},
      {{1, -1, 0}, {-1, 0, 0}, mu, mut},
  };
}
inline Vector6d example2_wrench() { return (Vector6d() << 5, 0, 9.81, 2, 0, 0).finished(); }

}  // namespace handsim::gfo::testing
