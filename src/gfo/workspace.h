// Private to gfo: sizing the solvers' workspace so that an allocation that throws leaves
// the solver valid.
#pragma once

#include <Eigen/Core>

namespace handsim::gfo::detail {

// Eigen's resize() of a heap-allocated matrix frees the old storage before it allocates
// the new one, and keeps the freed pointer when that allocation throws std::bad_alloc:
// the matrix would free it again when destroyed. Releasing the storage first, by a swap
// with an empty matrix, leaves a valid empty one behind instead. Matrices with inline
// storage (a fixed maximum size) never allocate and are resized as they are.
template <class M>
void resize_workspace(M& m, Eigen::Index rows, Eigen::Index cols) {
  if constexpr (M::MaxSizeAtCompileTime == Eigen::Dynamic)
    if (m.rows() != rows || m.cols() != cols) M().swap(m);
  m.resize(rows, cols);
}
template <class V>
void resize_workspace(V& v, Eigen::Index size) {
  if constexpr (V::MaxSizeAtCompileTime == Eigen::Dynamic)
    if (v.size() != size) V().swap(v);
  v.resize(size);
}

}  // namespace handsim::gfo::detail
