#pragma once
// What every pair term sees of one interacting pair i-j (i the particle being updated).
#include "sph/core/types.hpp"

namespace sph {

struct Pair {
  real rx, rz, r2;    // r_ij = x_i - x_j and its squared length
  real fac;           // grad_i W_ij = r_ij * fac
  real dvx, dvz;      // v_ij = v_i - v_j
  real rho_i, rho_j;
  real m_j;
  real c_i, c_j;      // sound speeds
};

// r^2 kept off zero for a particle paired with itself. By value, not std::max's reference: in the pair loop
// with the gradient correction the reference became a masked load from a per-lane temporary, which GCC 12
// cannot vectorise, and the whole loop ran scalar.
inline real squared_distance(real rx, real rz, real tiny) {
  const real r2 = rx * rx + rz * rz;
  return r2 > tiny ? r2 : tiny;
}

}  // namespace sph
