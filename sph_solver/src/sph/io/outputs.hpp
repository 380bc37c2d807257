#pragma once
// Run outputs (DESIGN.md §4): particle snapshots in HDF5 with an XDMF index ParaView opens,
// gauges.h5 (one group per gauge: t, value, attributes kind and position), summary.json.
// Every file is written under a temporary name and renamed when complete.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sph/gauges/gauges.hpp"
#include "sph/sim/state.hpp"

namespace sph {

namespace fs = std::filesystem;

class SnapshotWriter {
 public:
  // writes_files = false keeps the list of snapshots only (the ranks other than 0 of a split run).
  explicit SnapshotWriter(fs::path out_dir, bool writes_files = true);
  // Writes particles/snap_NNNNN.h5 and rewrites particles.xdmf listing all snapshots so far.
  void write(const State& s);
  void write(const ParticleStore& p, const TaitEOS& eos, double t);
  int count() const { return static_cast<int>(entries_.size()); }
  // Restores the list of snapshots already on disk (restart).
  void restore(const std::vector<double>& times, const std::vector<std::size_t>& sizes);
  const std::vector<double>& times() const { return times_; }
  const std::vector<std::size_t>& sizes() const { return sizes_; }

 private:
  void write_xdmf() const;
  fs::path dir_;
  bool files_ = true;
  std::vector<std::string> entries_;
  std::vector<double> times_;
  std::vector<std::size_t> sizes_;
};

void write_gauges(const fs::path& path, const std::vector<GaugeSeries>& series);
void write_json(const fs::path& path, const nlohmann::json& j);
// Renames tmp over final once a file is complete.
void commit_file(const fs::path& tmp, const fs::path& final_path);

}  // namespace sph
