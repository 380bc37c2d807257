#pragma once
// The run's health over time, for stability studies: the worst density deviation, the largest speed,
// the fluid's kinetic, potential and elastic energy, the fluid particle count and the time step, sampled
// every output.diagnostics_interval and written to diagnostics.h5.
#include <filesystem>
#include <vector>

#include "sph/io/hdf5_file.hpp"
#include "sph/parallel/communicator.hpp"
#include "sph/sim/state.hpp"

namespace sph {

struct DiagnosticsSeries {
  std::vector<double> t, dt, max_density_deviation, max_speed, kinetic, potential, elastic, fluid_particles;
  // Potential energy is measured from the lowest fluid particle of the first sample, so that the initial
  // potential energy is the energy a column can release by collapsing.
  double datum_z = 0;
  bool datum_set = false;

  std::size_t size() const { return t.size(); }
  // Every rank of a split run calls it; all end with the same sample.
  void sample(const State& s, Communicator& comm, double dt);
  void write(const std::filesystem::path& path) const;
  // Into and out of a checkpoint group, so that a restarted run's series continues the stopped one's.
  void save(H5Group& g) const;
  void load(const H5Group& g);
};

}  // namespace sph
