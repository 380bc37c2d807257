#pragma once
// Everything a time step reads and writes, with the two operations every integrator needs:
// evaluate() (sort into cells, then the interaction pass) and place_bodies(t) (prescribed motion).
#include <cmath>
#include <optional>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/parallel/slab_decomposition.hpp"
#include "sph/physics/interaction.hpp"
#include "sph/scene/scene.hpp"

namespace sph {

struct Body {
  MotionSpec motion;
  double disp = 0;                        // current displacement along motion.direction (m)
  double face_x = 0;                      // piston: x of the paddle face at rest
  double gauge_zero = NAN;                // piston: still level its absorption gauge read at t = 0 (z, m)
  std::size_t gauge_body = 0;             // piston: the body whose absorption gauge it reads (itself, or the
                                          // surface layer of a layered paddle: one gauge for all layers)
  double displaced = 0;                   // layered paddle (its gauge body): the water volume its wet layers
                                          // displace, per unit width (m^2), as of the last step
  double displaced_mean = 0;              // ... and its running mean
  // Acceleration along motion.direction (m/s^2): the change of velocity between the last two placements
  // (a wall pressure extrapolated from the fluid needs it); velocity_time: when velocity_last was taken.
  double accel = 0, velocity_last = 0, velocity_time = NAN;
  std::string name;
  std::optional<PistonWavemaker> piston;  // set for a wave-maker: its motion is decided step by step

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
  std::vector<Vec2> body_accel;      // per body, for the wall pressure (adami2012)
  double t = 0;
  long step = 0;
  long evaluations = 0;
  double pair_pass_s = 0;  // wall time in the force pass (the work a rank's slab sets; MPI load balance)
  // Set when the run is split over several MPI ranks (null on one rank): then p holds this rank's
  // particles between the ghosts of its neighbours, p[owned_begin(), owned_end()).
  SlabDecomposition* slabs = nullptr;

  std::size_t owned_begin() const { return slabs ? slabs->halo_front() : 0; }
  std::size_t owned_end() const { return p.size() - (slabs ? slabs->halo_back() : 0); }

  void evaluate();
  void place_bodies(double time);
  // Wave-makers read their absorption gauges and fix their velocity for the step [t, t + dt].
  void steer_wavemakers(double dt);
  // Zeroes each wave-maker's gauge on the still water at the start, as a laboratory gauge is: the
  // kernel-sum surface of a coarse particle lattice sits a fraction of dp off the nominal level, and an
  // uncorrected offset would drive the paddle steadily through the absorption term.
  void zero_wavemaker_gauges();
  // Passive damping zones: fluid velocities relaxed over the step.
  void apply_damping(double dt);
  // Dynamic boundary particles never go below rho0 (no suction on walls), as in SPHysics.
  void clamp_boundary_density();
};

}  // namespace sph
