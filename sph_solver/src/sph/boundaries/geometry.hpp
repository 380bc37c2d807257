#pragma once
// Particles from the scene's regions: fluid on a dp lattice, walls as solid boundary-particle blocks
// (dynamic boundary condition, Dalrymple & Knio 2001, Crespo et al. 2007), with hydrostatic initial density.
#include <vector>

#include "sph/core/particles.hpp"
#include "sph/scene/scene.hpp"

namespace sph {

struct BuiltParticles {
  ParticleStore particles;
  std::size_t n_fluid = 0, n_boundary = 0;
};

// Wall-particle positions of one wall (all its layers).
std::vector<Point> wall_points(const WallSpec& w, double dp);

// Moving bodies a wall makes: none if fixed; one per particle row for a paddle coupled in profile mode
// (each row follows the far field's u at its own height); one otherwise.
int wall_bodies(const WallSpec& w, double dp);
// The row (0 = bottom) of a point of a layered paddle.
int paddle_row(const WallSpec& w, double z, double dp);
BuiltParticles build_particles(const Scene& scene);

}  // namespace sph
