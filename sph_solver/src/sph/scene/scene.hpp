#pragma once
// Scene description (TOML) read into plain structs, validated before any particle is made.
// Every value is SI. Unknown keys, wrong types, impossible geometry and an under-resolved sound speed
// are reported as one SceneError naming the key and what would be valid.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sph/boundaries/piston_wavemaker.hpp"
#include "sph/core/types.hpp"
#include "sph/physics/interaction.hpp"

namespace sph {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Point {
  double x = 0, z = 0;
};

struct Region {
  enum class Shape { Box, Polygon, Tank };
  Shape shape = Shape::Box;
  Point min, max;                 // box and tank (tank: inner faces; open at the top)
  std::vector<Point> polygon;     // polygon vertices, closed implicitly
  double surface = NAN;           // fluid: z of the free surface its initial hydrostatic pressure is measured
                                  // from (NaN: the top of each particle column, as for a dam-break block)
  double jitter = 0;              // fluid: random displacement of each lattice point, up to this fraction of dp
                                  // in x and in z (a disordered start; reproducible: a hash of the point index)
  bool contains(double x, double z) const;  // box and polygon
};

struct MotionSpec {
  enum class Type { None, Sinusoidal, Piston };
  Type type = Type::None;
  double amplitude = 0, period = 1, phase = 0, ramp = 0;  // sinusoidal: A sin(2 pi t/T + phase), ramped
  Point direction{1, 0};
  PistonSpec piston;                                       // piston: a wave-maker moving along x
};

struct WallSpec {
  std::string name;
  Region region;
  int layers = 0;          // particle rows (a piston's columns); 0 until read: the default needs h (scene.cpp)
  bool two_sided = false;  // water on two opposite sides: each half acts only on its own side's fluid
  MotionSpec motion;
};

struct GaugeSpec {
  enum class Kind { Pressure, Velocity, Elevation, SurgeFront, Force, Overtopping, Paddle };  // Paddle: made for each piston
  std::string name;
  Kind kind = Kind::Pressure;
  Point position;      // pressure/velocity: the point; elevation: x of the vertical line; overtopping: the
                       // crest, (x of the wall's middle, z of its top)
  double origin = 0;   // surge_front: x of the wall face the front is measured from
  int wall = 0;        // force, overtopping: 1 + index of the wall; paddle: the body index
  Point seg_min{-1e300, -1e300}, seg_max{1e300, 1e300};  // force: the segment of that wall
  double still_water_level = 0;  // elevation: reported as z - still_water_level
  double count_above = 0;        // overtopping: fluid crossing the line above this z counts (the wall's mid-height)
};

// Passive damping zone (as in DualSPHysics, Altomare et al. 2017): fluid velocity relaxed towards zero,
// v <- v exp(-strength xi^2 dt), xi rising from 0 at x_start to 1 at x_end.
struct DampingSpec {
  double x_start = 0, x_end = 0, strength = 0;
};

enum class IntegratorKind { Verlet, Symplectic, PredictorCorrector };
inline constexpr const char* integrator_names = "verlet, symplectic, predictor_corrector";

struct Scene {
  std::string source;          // file it came from
  std::string name, type, description;
  Point domain_min, domain_max;
  double dp = 0, h_factor = 1.3;
  double max_particles = 1e8;  // resolution.max_particles: scenes that would make more are refused
  PhysicsOptions physics;      // resolved: h, c0, B filled in
  double c0_coef = 0;          // c0 = c0_coef sqrt(g h_ref) unless physics.c0 given
  double reference_depth = 0;  // h_ref (m); default: the tallest fluid column
  double expected_speed = 0;   // default sqrt(2 g H) for the tallest fluid column H
  int shepard_every = 0;
  double rho_min = 700, rho_max = 1300;

  double t_end = 0, cfl = 0.2, dt_floor_ratio = 1e-3;
  IntegratorKind integrator = IntegratorKind::Symplectic;
  int verlet_euler_every = 40;

  double gauge_interval = 0.01, snapshot_interval = 0, checkpoint_interval = 0;  // s; 0 = off
  double diagnostics_interval = 0;  // s; the run's health (diagnostics.h5); 0: time.end / 500
  double checkpoint_wall_interval = 600;  // s of wall time between checkpoints of long runs
  bool write_final_snapshot = true;

  std::vector<Region> fluid;
  std::vector<WallSpec> walls;
  std::vector<GaugeSpec> gauges;
  std::vector<DampingSpec> damping;
  std::vector<std::string> warnings;  // physics outside a theory's range: printed, recorded in summary.json

  std::string resolved_toml;   // the scene after overrides, as it ran
};

// Reads and validates a scene file; overrides are "section.key=value" with a TOML value.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
// Same, from TOML text (for tests); `source` names it in messages.
Scene parse_scene(const std::string& text, const std::string& source, const std::vector<std::string>& overrides = {});

}  // namespace sph
