#pragma once
// Scalar types. Positions are integrated in double (small increments on long flumes); every other
// field and the pair loop work in float, the precision of the physics itself.
#include <cstdint>

namespace sph {

using real = float;
using pos_t = double;

struct Vec2 {
  real x = 0, z = 0;
};

enum class Kind : std::uint8_t { Fluid = 0, Wall = 1, Moving = 2 };

inline constexpr real kPi = 3.14159265358979323846f;

}  // namespace sph
