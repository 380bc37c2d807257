#pragma once
// Exact save and load of the particle store (every field, in its current order), for checkpoints.
#include "sph/core/particles.hpp"
#include "sph/io/hdf5_file.hpp"

namespace sph {

void save_particles(H5Group& g, ParticleStore& p);
ParticleStore load_particles(const H5Group& g);

}  // namespace sph
