#pragma once
// Everything a time step reads and writes, with the two operations every integrator needs:
// evaluate() (sort into cells, then the interaction pass) and place_bodies(t) (prescribed motion).
#include <cmath>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/physics/interaction.hpp"
#include "sph/scene/scene.hpp"

namespace sph {

struct Body {
  MotionSpec motion;
  double disp = 0;  // current displacement along motion.direction (m)

  double displacement(double t) const;
  double velocity(double t) const;
};

struct State {
  const Scene* scene = nullptr;
  PhysicsOptions physics;
  ParticleStore p;
  CellGrid grid;
  Derivatives d;
  PairScratch scratch;
  ForceFunction force = nullptr;
  std::vector<Body> bodies;          // index 0 unused: body numbers start at 1
  std::vector<LostParticle> lost;
  double t = 0;
  long step = 0;
  long evaluations = 0;

  void evaluate();
  void place_bodies(double time);
  // Dynamic boundary particles never go below rho0 (no suction on walls), as in SPHysics.
  void clamp_boundary_density();
};

}  // namespace sph
