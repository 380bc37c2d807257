#include "sph/sim/simulation.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <limits>

#include "sph/boundaries/geometry.hpp"
#include "sph/io/checkpoint.hpp"
#include "sph/io/hdf5_file.hpp"
#include <cstring>

namespace sph {

namespace {
using clock_type = std::chrono::steady_clock;
// Per body: PistonWavemaker::State (its scalars, then the notches), gauge zero, displaced and its mean.
constexpr std::size_t kPistonScalars = 11;
static_assert(sizeof(PistonWavemaker::State) == (kPistonScalars + PistonWavemaker::kNotchValues) * sizeof(double),
              "the checkpoint writes and reads each of PistonWavemaker::State's scalars by name: add a new one there");
constexpr std::size_t kPistonValues = kPistonScalars + PistonWavemaker::kNotchValues + 3;

// SIGINT or SIGTERM ends a run at the end of its step with a checkpoint, as --max-steps does, so that a long run
// stopped by its user keeps all it computed; a second signal stops at once.
volatile std::sig_atomic_t g_stop_signal = 0;

void request_stop(int signal) {
  if (g_stop_signal != 0) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_stop_signal = signal;
}

// request_stop for SIGINT and SIGTERM while a run lasts; the previous handlers afterwards.
class StopOnSignal {
 public:
  StopOnSignal() : int_(std::signal(SIGINT, request_stop)), term_(std::signal(SIGTERM, request_stop)) { g_stop_signal = 0; }
  ~StopOnSignal() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  void (*int_)(int);
  void (*term_)(int);
};

const char* signal_name(int signal) { return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal"; }

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

const char* kernel_name(KernelKind k) {
  return k == KernelKind::WendlandC2 ? "wendland_c2" : k == KernelKind::CubicSpline ? "cubic_spline" : "quadratic";
}
const char* viscosity_name(ViscosityKind v) {
  return v == ViscosityKind::Laminar ? "laminar" : v == ViscosityKind::LaminarSps ? "laminar_sps" : "artificial";
}
const char* diffusion_name(DiffusionKind d) {
  switch (d) {
    case DiffusionKind::Molteni2009: return "molteni2009";
    case DiffusionKind::Fourtakas2019: return "fourtakas2019";
    case DiffusionKind::Antuono2010: return "antuono2010";
    case DiffusionKind::None: break;
  }
  return "none";
}
}  // namespace

Simulation::Simulation(Scene scene, RunOptions options)
    : scene_(std::move(scene)), opt_(std::move(options)), comm_(Communicator::world()),
      snapshots_(opt_.out_dir, comm_.root()) {
  if (opt_.threads > 0) omp_set_num_threads(opt_.threads);
  state_.scene = &scene_;
  state_.physics = scene_.physics;
  state_.force = select_force_function(scene_.physics);
  integrator_ = make_integrator(scene_.integrator, scene_.verlet_euler_every);
  state_.bodies.resize(1);
  for (const auto& w : scene_.walls) {
    const int n = wall_bodies(w, scene_.dp);
    const std::size_t first = state_.bodies.size();
    const PistonSpec& ps = w.motion.piston;
    // A layered paddle reads one gauge, placed by its row just below the still-water level.
    const std::size_t reference = first + (n > 1 ? paddle_row(w, ps.still_water_level - 0.5 * scene_.dp, scene_.dp) : 0);
    for (int j = 0; j < n; ++j) {
      Body b;
      b.motion = w.motion;
      b.name = n > 1 ? w.name + "[" + std::to_string(j) + "]" : w.name;
      b.face_x = w.region.max.x;
      b.gauge_body = n > 1 ? reference : first + j;
      if (w.motion.type == MotionSpec::Type::Piston) {
        PistonSpec layer = ps;
        layer.layer_z = w.region.min.z + (j + 0.5) * scene_.dp - (ps.still_water_level - ps.depth);
        b.piston.emplace(layer);
      }
      state_.bodies.push_back(std::move(b));
    }
    if (n > 1) state_.bodies[reference].name = w.name;
  }
  gauges_ = Gauges(scene_, state_.bodies);
  if (comm_.root())
    for (const auto& w : scene_.warnings) std::fprintf(stderr, "sph: warning: %s\n", w.c_str());
}

void Simulation::make_grid() {
  // Cells exactly one kernel support (2h) wide, over the domain and every wall (with the travel of moving
  // ones), so that a coarser dp never pushes wall layers out of the grid.
  double x0 = scene_.domain_min.x, z0 = scene_.domain_min.z, x1 = scene_.domain_max.x, z1 = scene_.domain_max.z;
  double travel = 0;
  for (const Body& b : state_.bodies)
    travel = std::max({travel, std::abs(b.motion.amplitude) * 2, b.piston ? 2 * b.piston->stroke() + 2 * b.motion.piston.depth : 0.0});
  for (std::size_t i = 0; i < state_.p.size(); ++i) {
    if (state_.p.kind[i] == Kind::Fluid) continue;
    const double pad = state_.p.kind[i] == Kind::Moving ? travel : 0;
    x0 = std::min(x0, state_.p.x[i] - pad); x1 = std::max(x1, state_.p.x[i] + pad);
    z0 = std::min(z0, state_.p.z[i] - pad); z1 = std::max(z1, state_.p.z[i] + pad);
  }
  const double margin = 2 * scene_.physics.h;
  state_.grid = CellGrid(x0 - margin, z0 - margin, x1 + margin, z1 + margin, static_cast<real>(2 * scene_.physics.h));
  state_.grid.set_fluid_bounds(scene_.domain_min.x, scene_.domain_min.z, scene_.domain_max.x, scene_.domain_max.z);
}

void Simulation::initialise() {
  BuiltParticles built = build_particles(scene_);
  state_.p = std::move(built.particles);
  make_grid();
  n_fluid0_ = built.n_fluid;
  n_boundary_ = built.n_boundary;
  stats_.initial_fluid_mass = fluid_mass();  // every rank still holds every particle
  split(false);
  state_.place_bodies(0);
  state_.evaluate();
  state_.zero_wavemaker_gauges();
  const double lost = slabs_ ? comm_.sum(static_cast<double>(state_.lost.size())) : state_.lost.size();
  if (lost > 0)
    throw SceneError(scene_.source + ": " + std::to_string(static_cast<long>(lost)) +
                     " particles start outside the domain; enlarge domain.min/max");
  last_dt_ = stable_dt();
  record_outputs(false);
}

double Simulation::stable_dt() const {
  const double h = scene_.physics.h;
  const double dt_force = state_.d.max_acc > 0 ? std::sqrt(h / state_.d.max_acc) : 1e30;
  return scene_.cfl * std::min<double>(dt_force, state_.d.dt_cv);
}

double Simulation::fluid_mass() const {
  double m = 0;
  for (std::size_t i = state_.owned_begin(); i < state_.owned_end(); ++i)
    if (state_.p.kind[i] == Kind::Fluid) m += state_.p.mass[i];
  return slabs_ ? comm_.sum(m) : m;
}

void Simulation::split(bool with_derivatives, const std::vector<int>& stored_cuts) {
  if (comm_.size() == 1) return;
  slabs_ = std::make_unique<SlabDecomposition>(comm_, state_.grid);
  if (!slabs_->set_cuts(stored_cuts)) slabs_->balance(slabs_->column_load(state_.p, 0, state_.p.size(), false));
  const std::vector<std::uint32_t> mine = slabs_->owned_indices(state_.p);
  state_.p.permute(mine);
  if (with_derivatives) {
    Derivatives& d = state_.d;
    for (std::vector<real>* v : {&d.ax, &d.az, &d.drho, &d.advect_x, &d.advect_z}) {
      if (v->empty()) continue;
      std::vector<real> kept(mine.size());
      for (std::size_t k = 0; k < mine.size(); ++k) kept[k] = (*v)[mine[k]];
      v->swap(kept);
    }
  }
  state_.slabs = slabs_.get();
  state_.scratch.share_with_ghosts = [s = slabs_.get()](std::vector<real>& a, std::vector<real>& b) {
    s->share_with_ghosts(a, b);
  };
}

ParticleStore Simulation::gather_particles(Derivatives* d) {
  const std::size_t b = state_.owned_begin(), e = state_.owned_end();
  std::vector<char> buf;
  pack_particles(state_.p, b, e, buf);
  // Packed buffers are field by field per rank: unpack them rank by rank.
  const std::uint64_t mine = e - b;
  std::vector<char> count_bytes(sizeof mine);
  std::memcpy(count_bytes.data(), &mine, sizeof mine);
  const std::vector<char> counts = comm_.gather(count_bytes), packed = comm_.gather(buf);
  ParticleStore all;
  const std::size_t per = particle_bytes(all);
  std::size_t at = 0;
  for (std::size_t r = 0; r * sizeof mine < counts.size(); ++r) {
    std::uint64_t k = 0;
    std::memcpy(&k, counts.data() + r * sizeof mine, sizeof k);
    append_particles(all, std::vector<char>(packed.begin() + at, packed.begin() + at + k * per));
    at += k * per;
  }
  if (d) {
    const Derivatives& sd = state_.d;
    const bool advect = !sd.advect_x.empty();
    const int per = advect ? 5 : 3;
    std::vector<real> mine;
    mine.reserve(per * (e - b));
    for (std::size_t i = b; i < e; ++i) {
      mine.insert(mine.end(), {sd.ax[i], sd.az[i], sd.drho[i]});
      if (advect) mine.insert(mine.end(), {sd.advect_x[i], sd.advect_z[i]});
    }
    std::vector<char> bytes(mine.size() * sizeof(real));
    std::memcpy(bytes.data(), mine.data(), bytes.size());
    const std::vector<char> got = comm_.gather(bytes);
    std::vector<real> flat(got.size() / sizeof(real));
    std::memcpy(flat.data(), got.data(), got.size());
    const std::size_t n = flat.size() / per;
    d->resize(n, advect, false);
    for (std::size_t i = 0; i < n; ++i) {
      d->ax[i] = flat[per * i]; d->az[i] = flat[per * i + 1]; d->drho[i] = flat[per * i + 2];
      if (advect) { d->advect_x[i] = flat[per * i + 3]; d->advect_z[i] = flat[per * i + 4]; }
    }
    d->max_acc = sd.max_acc;
    d->dt_cv = sd.dt_cv;
  }
  return all;
}

std::vector<LostParticle> Simulation::gather_lost() {
  if (!slabs_) return state_.lost;
  std::vector<char> buf(state_.lost.size() * sizeof(LostParticle));
  if (!buf.empty()) std::memcpy(buf.data(), state_.lost.data(), buf.size());
  const std::vector<char> got = comm_.gather(buf);
  std::vector<LostParticle> all(got.size() / sizeof(LostParticle));
  if (!got.empty()) std::memcpy(all.data(), got.data(), got.size());
  return all;
}

void Simulation::write_snapshot() {
  if (!slabs_) {
    snapshots_.write(state_);
    return;
  }
  const ParticleStore all = gather_particles(nullptr);
  snapshots_.write(all, state_.physics.eos, state_.t);
}

std::string Simulation::check_stability(double dt) {
  const ParticleStore& p = state_.p;
  const real rho0 = scene_.physics.eos.rho0;
  const real lo = static_cast<real>(scene_.rho_min), hi = static_cast<real>(scene_.rho_max);
  std::size_t bad = std::numeric_limits<std::size_t>::max();
  real worst_dev = 0, worst_v2 = 0;
  const std::size_t b = state_.owned_begin(), n = state_.owned_end();
  std::size_t fluid_left = 0;
#pragma omp parallel
  {
    real dev_local = 0, v2_local = 0;
    std::size_t bad_local = std::numeric_limits<std::size_t>::max();
#pragma omp for schedule(static) nowait reduction(+ : fluid_left)
    for (std::size_t i = b; i < n; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      ++fluid_left;
      const bool finite = std::isfinite(p.x[i]) && std::isfinite(p.z[i]) && std::isfinite(p.vx[i]) &&
                          std::isfinite(p.vz[i]) && std::isfinite(p.rho[i]);
      if (!finite || p.rho[i] < lo || p.rho[i] > hi) bad_local = std::min(bad_local, i);
      const real dev = std::abs(p.rho[i] / rho0 - 1);
      dev_local = std::max(dev_local, dev);
      v2_local = std::max(v2_local, p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i]);
    }
#pragma omp critical
    {
      bad = std::min(bad, bad_local);
      worst_dev = std::max(worst_dev, dev_local);
      worst_v2 = std::max(worst_v2, v2_local);
    }
  }
  char msg[512];
  auto where = [&](std::size_t i) {
    char at[320];
    std::snprintf(at, sizeof at, "step %ld (t = %.6g s), particle id %u at (%.4g, %.4g) m, rho = %.6g kg/m^3, v = (%.4g, %.4g) m/s",
                  state_.step, state_.t, p.id[i], p.x[i], p.z[i], p.rho[i], p.vx[i], p.vz[i]);
    return std::string(at);
  };
  std::string why;
  if (bad != std::numeric_limits<std::size_t>::max()) {
    const bool finite = std::isfinite(p.x[bad]) && std::isfinite(p.z[bad]) && std::isfinite(p.vx[bad]) &&
                        std::isfinite(p.vz[bad]) && std::isfinite(p.rho[bad]);
    std::snprintf(msg, sizeof msg, "unstable: density outside the band [%g, %g] kg/m^3 at ", scene_.rho_min, scene_.rho_max);
    why = finite ? std::string(msg) + where(bad) : "unstable: non-finite value (NaN/inf) at " + where(bad);
  }
  if (slabs_) {
    // One reduction: the lowest rank with a bad particle (the first in the global cell order, as on one
    // rank), the density deviation, whether fluid is left anywhere, the largest speed. Every rank then stops
    // with its message.
    const int ranks = comm_.size();
    double v[4] = {why.empty() ? 0.0 : static_cast<double>(ranks - comm_.rank()), static_cast<double>(worst_dev),
                   fluid_left > 0 ? 1.0 : 0.0, std::isfinite(worst_v2) ? static_cast<double>(worst_v2) : 0.0};
    comm_.max(v, 4);
    worst_v2 = static_cast<real>(v[3]);
    worst_dev = static_cast<real>(v[1]);
    fluid_left = v[2] > 0 ? 1 : 0;
    if (v[0] > 0) comm_.bcast(why, ranks - static_cast<int>(v[0]));
  }
  stats_.max_density_deviation = std::max(stats_.max_density_deviation, static_cast<double>(worst_dev));
  if (std::isfinite(worst_v2)) stats_.max_speed = std::max(stats_.max_speed, std::sqrt(static_cast<double>(worst_v2)));
  if (!why.empty()) return why;
  const double floor = scene_.dt_floor_ratio * scene_.cfl * scene_.physics.h / scene_.physics.eos.c0;
  if (dt < floor) {
    std::snprintf(msg, sizeof msg, "unstable: time step %.3g s fell below the floor %.3g s (time.dt_floor_ratio = %g) at step %ld (t = %.6g s); largest fluid acceleration %.4g m/s^2",
                  dt, floor, scene_.dt_floor_ratio, state_.step, state_.t, static_cast<double>(state_.d.max_acc));
    return msg;
  }
  if (fluid_left == 0) return "unstable: every fluid particle has left the domain";
  return "";
}

void Simulation::record_outputs(bool final_step) {
  const double eps = 1e-9 * std::max(1.0, scene_.t_end);
  const bool sampled_now = !gauges_.empty() && !gauges_.series().front().t.empty() && gauges_.series().front().t.back() >= state_.t;
  if (!gauges_.empty() && !sampled_now && (state_.t + eps >= sched_.next_gauge || final_step)) {
    gauges_.sample(state_);
    // 0: every step (stepping next_gauge by a tiny interval instead would loop dt/1e-12 times a step, and
    // forever once t is large enough that the increment rounds away)
    if (scene_.gauge_interval > 0)
      while (sched_.next_gauge <= state_.t + eps) sched_.next_gauge += scene_.gauge_interval;
    else
      sched_.next_gauge = state_.t;
  }
  const bool diag_sampled_now = diagnostics_.size() > 0 && diagnostics_.t.back() >= state_.t;
  if (!diag_sampled_now && (state_.t + eps >= sched_.next_diagnostics || final_step)) {
    diagnostics_.sample(state_, comm_, last_dt_);
    while (sched_.next_diagnostics <= state_.t + eps) sched_.next_diagnostics += scene_.diagnostics_interval;
  }
  const bool snap_due = scene_.snapshot_interval > 0 && state_.t + eps >= sched_.next_snapshot;
  if (snap_due || (final_step && scene_.write_final_snapshot && (snapshots_.times().empty() || snapshots_.times().back() < state_.t))) {
    write_snapshot();
    if (scene_.snapshot_interval > 0)
      while (sched_.next_snapshot <= state_.t + eps) sched_.next_snapshot += scene_.snapshot_interval;
  }
}

void Simulation::write_checkpoint() {
  // One file whatever the rank count: particles and their derivatives in global id order, with the run's
  // order (the cell order, ranks concatenated) beside them, so that a restart on any number of ranks
  // starts from the same state and one on the same single rank continues bit for bit.
  Derivatives gathered_d;
  ParticleStore p_id = slabs_ ? gather_particles(&gathered_d) : state_.p;
  const Derivatives& d = slabs_ ? gathered_d : state_.d;
  const std::vector<LostParticle> lost = gather_lost();
  const std::vector<double> overtopped = gauges_.overtopped_totals(state_);
  if (!comm_.root()) return;
  std::vector<std::uint32_t> by_id(p_id.size()), run_order(p_id.size());
  for (std::size_t i = 0; i < by_id.size(); ++i) by_id[i] = static_cast<std::uint32_t>(i);
  std::sort(by_id.begin(), by_id.end(), [&](std::uint32_t a, std::uint32_t b) { return p_id.id[a] < p_id.id[b]; });
  for (std::size_t k = 0; k < by_id.size(); ++k) run_order[by_id[k]] = static_cast<std::uint32_t>(k);
  p_id.permute(by_id);
  auto in_id_order = [&](const std::vector<real>& v) {
    std::vector<real> out(v.empty() ? 0 : by_id.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = v[by_id[k]];
    return out;
  };
  const fs::path final_path = opt_.out_dir / "checkpoint.h5", tmp = opt_.out_dir / "checkpoint.h5.tmp";
  {
    H5File f = H5File::create(tmp.string());
    f.attr("scene", scene_.resolved_toml);
    f.attr("t", state_.t);
    f.attr("step", static_cast<double>(state_.step));
    f.attr("evaluations", static_cast<double>(state_.evaluations));
    f.attr("next_gauge", sched_.next_gauge);
    f.attr("next_snapshot", sched_.next_snapshot);
    f.attr("next_checkpoint", sched_.next_checkpoint);
    f.attr("next_diagnostics", sched_.next_diagnostics);
    f.attr("max_speed", stats_.max_speed);
    f.attr("dt_min", stats_.dt_min);
    f.attr("dt_max", stats_.dt_max);
    f.attr("max_density_deviation", stats_.max_density_deviation);
    f.attr("initial_fluid_mass", stats_.initial_fluid_mass);
    f.attr("wall_time", stats_.wall_time);
    f.attr("restarts", static_cast<double>(stats_.restarts));
    f.attr("n_fluid0", static_cast<double>(n_fluid0_));
    f.attr("n_boundary", static_cast<double>(n_boundary_));
    f.attr("ranks", static_cast<double>(comm_.size()));
    H5Group pg = f.group("particles");
    save_particles(pg, p_id);
    f.write("run_order", run_order);
    if (slabs_) {
      std::vector<std::int64_t> cuts(slabs_->cuts().begin(), slabs_->cuts().end());
      f.write("slab_cuts", cuts);
    }
    // The derivatives of the stored state go too: recomputing them would use a later SPS stress.
    H5Group dg = f.group("derivatives");
    dg.write("ax", in_id_order(d.ax)); dg.write("az", in_id_order(d.az)); dg.write("drho", in_id_order(d.drho));
    dg.write("advect_x", in_id_order(d.advect_x)); dg.write("advect_z", in_id_order(d.advect_z));
    dg.attr("max_acc", static_cast<double>(d.max_acc));
    dg.attr("dt_cv", static_cast<double>(d.dt_cv));
    std::vector<double> disp;
    std::vector<double> piston_state;  // kPistonValues per body
    for (const Body& b : state_.bodies) {
      disp.push_back(b.disp);
      const auto ps = b.piston ? b.piston->state() : PistonWavemaker::State{};
      piston_state.insert(piston_state.end(), {ps.t, ps.x, ps.u, ps.mean, ps.correction, ps.drift, ps.error_mean,
                                               ps.error_lp, ps.error_mean2, ps.target_x, ps.error_lag});
      piston_state.insert(piston_state.end(), std::begin(ps.notch), std::end(ps.notch));
      piston_state.insert(piston_state.end(), {b.gauge_zero, b.displaced, b.displaced_mean});
    }
    f.write("body_displacement", disp);
    f.write("piston_state", piston_state);
    H5Group lg = f.group("lost");
    std::vector<std::uint32_t> ids;
    std::vector<double> lx, lz;
    std::vector<std::uint8_t> lk;
    for (const auto& l : lost) { ids.push_back(l.id); lx.push_back(l.x); lz.push_back(l.z); lk.push_back(static_cast<std::uint8_t>(l.kind)); }
    lg.write("id", ids); lg.write("x", lx); lg.write("z", lz); lg.write("kind", lk);
    H5Group gg = f.group("gauges");
    for (const auto& s : gauges_.series()) {
      H5Group g1 = gg.group(s.spec.name);
      g1.write("t", s.t); g1.write("value", s.value); g1.write("value_z", s.value_z);
      g1.write("velocity", s.velocity); g1.write("correction", s.correction);
      g1.write("drift", s.drift); g1.write("eta_gauge", s.eta_gauge);
      g1.write("layer_force", s.layer_force); g1.write("layer_velocity", s.layer_velocity);
    }
    f.write("gauge_overtopped", overtopped);
    H5Group diag = f.group("diagnostics");
    diagnostics_.save(diag);
    H5Group sg = f.group("snapshots");
    std::vector<std::uint32_t> sizes(snapshots_.sizes().begin(), snapshots_.sizes().end());
    sg.write("t", snapshots_.times());
    sg.write("n", sizes);
  }
  commit_file(tmp, final_path);
}

void Simulation::read_checkpoint() {
  const fs::path path = opt_.out_dir / "checkpoint.h5";
  if (!fs::exists(path)) throw SceneError(path.string() + ": no checkpoint to restart from (run without --restart first)");
  H5File f = H5File::open(path.string());
  // The scene must be the one that wrote the checkpoint, except for its end time.
  const Scene saved = parse_scene(f.attr_string("scene"), path.string() + " (stored scene)",
                                  {"time.end=" + std::to_string(scene_.t_end)});
  const Scene now = parse_scene(scene_.resolved_toml, scene_.source, {"time.end=" + std::to_string(scene_.t_end)});
  if (saved.resolved_toml != now.resolved_toml)
    throw SceneError(scene_.source + ": differs from the scene stored in " + path.string() +
                     " (only time.end may change on restart)");
  state_.p = load_particles(f.open_group("particles"));
  // Back in the order of the run that wrote it (checkpoints without run_order were written in it).
  std::vector<std::uint32_t> run_order;
  if (f.has("run_order")) run_order = f.read<std::uint32_t>("run_order");
  if (!run_order.empty()) state_.p.permute(run_order);
  make_grid();
  state_.t = f.attr_double("t");
  state_.step = static_cast<long>(f.attr_double("step"));
  state_.evaluations = static_cast<long>(f.attr_double("evaluations"));
  sched_ = {f.attr_double("next_gauge"), f.attr_double("next_snapshot"), f.attr_double("next_checkpoint"),
            f.attr_double("next_diagnostics")};
  stats_.max_speed = f.attr_double("max_speed");
  stats_.dt_min = f.attr_double("dt_min");
  stats_.dt_max = f.attr_double("dt_max");
  stats_.max_density_deviation = f.attr_double("max_density_deviation");
  stats_.initial_fluid_mass = f.attr_double("initial_fluid_mass");
  stats_.wall_time = f.attr_double("wall_time");
  stats_.restarts = static_cast<long>(f.attr_double("restarts")) + 1;
  n_fluid0_ = static_cast<std::size_t>(f.attr_double("n_fluid0"));
  n_boundary_ = static_cast<std::size_t>(f.attr_double("n_boundary"));
  const auto disp = f.read<double>("body_displacement");
  const auto ps = f.read<double>("piston_state");
  if (disp.size() != state_.bodies.size() || ps.size() != kPistonValues * disp.size())
    throw IoError(path.string() + ": moving bodies differ from the scene's, or the checkpoint was written by a solver "
                                  "with another piston state (" + std::to_string(ps.size()) + " values for " +
                                  std::to_string(disp.size()) + " bodies; this solver stores " +
                                  std::to_string(kPistonValues) + " per body)");
  for (std::size_t b = 0; b < state_.bodies.size(); ++b) {
    state_.bodies[b].disp = disp[b];
    const double* q = &ps[kPistonValues * b];
    if (state_.bodies[b].piston) {
      PistonWavemaker::State s{q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], q[9], q[10], {}};
      std::copy(q + kPistonScalars, q + kPistonScalars + PistonWavemaker::kNotchValues, s.notch);
      state_.bodies[b].piston->restore(s);
    }
    const double* rest = q + kPistonScalars + PistonWavemaker::kNotchValues;
    state_.bodies[b].gauge_zero = rest[0];
    state_.bodies[b].displaced = rest[1];
    state_.bodies[b].displaced_mean = rest[2];
  }
  const H5Group lg = f.open_group("lost");
  const auto ids = lg.read<std::uint32_t>("id");
  const auto lx = lg.read<double>("x"), lz = lg.read<double>("z");
  const auto lk = lg.read<std::uint8_t>("kind");
  if (comm_.root())  // one list of the particles lost so far, on rank 0
    for (std::size_t i = 0; i < ids.size(); ++i) state_.lost.push_back({ids[i], lx[i], lz[i], static_cast<Kind>(lk[i])});
  const H5Group gg = f.open_group("gauges");
  for (auto& s : gauges_.series()) {
    const H5Group g1 = gg.open_group(s.spec.name);
    s.t = g1.read<double>("t"); s.value = g1.read<double>("value"); s.value_z = g1.read<double>("value_z");
    s.velocity = g1.read<double>("velocity"); s.correction = g1.read<double>("correction");
    s.drift = g1.read<double>("drift"); s.eta_gauge = g1.read<double>("eta_gauge");
    if (!g1.has("layer_force"))
      throw IoError(path.string() + ": gauge " + s.spec.name + " has no layer_force (a checkpoint of an older solver)");
    s.layer_force = g1.read<double>("layer_force"); s.layer_velocity = g1.read<double>("layer_velocity");
  }
  if (f.has("gauge_overtopped")) {
    const auto overtopped = f.read<double>("gauge_overtopped");
    if (overtopped.size() != gauges_.series().size()) throw IoError(path.string() + ": gauges differ from the scene's");
    gauges_.restore_overtopped(overtopped, comm_.root());
  }
  diagnostics_.load(f.open_group("diagnostics"));
  const H5Group sg = f.open_group("snapshots");
  const auto st = sg.read<double>("t");
  const auto sn = sg.read<std::uint32_t>("n");
  snapshots_.restore(st, std::vector<std::size_t>(sn.begin(), sn.end()));
  const H5Group dg = f.open_group("derivatives");
  Derivatives& d = state_.d;
  d.ax = dg.read<real>("ax"); d.az = dg.read<real>("az"); d.drho = dg.read<real>("drho");
  d.advect_x = dg.read<real>("advect_x"); d.advect_z = dg.read<real>("advect_z");
  if (!run_order.empty())
    for (std::vector<real>* v : {&d.ax, &d.az, &d.drho, &d.advect_x, &d.advect_z}) {
      if (v->empty()) continue;
      std::vector<real> w(run_order.size());
      for (std::size_t k = 0; k < w.size(); ++k) w[k] = (*v)[run_order[k]];
      v->swap(w);
    }
  d.max_acc = static_cast<real>(dg.attr_double("max_acc"));
  d.dt_cv = static_cast<real>(dg.attr_double("dt_cv"));
  restarted_from_ = path.string();
  std::vector<int> cuts;
  if (f.has("slab_cuts")) for (const std::int64_t c : f.read<std::int64_t>("slab_cuts")) cuts.push_back(static_cast<int>(c));
  split(true, cuts);
  // The stored order is the cell order; this only rebuilds the cell starts.
  state_.grid.sort(state_.p, state_.lost);
}

void Simulation::progress_line(double wall, bool final) const {
  const double rate = steps_this_run_ / std::max(wall, 1e-9);
  const double done = state_.t / scene_.t_end;
  const double eta = done > 0 ? wall * (1 - done) / done : 0;
  std::fprintf(stderr, "\r[sph] t = %.4g / %.4g s  step %ld  %.0f steps/s  ETA %.0f s   %s", state_.t, scene_.t_end,
               state_.step, rate, final ? 0.0 : eta, final ? "\n" : "");
  std::fflush(stderr);
}

void Simulation::write_summary(double wall_this_run) {
  double n_fluid = 0, n_all = static_cast<double>(state_.owned_end() - state_.owned_begin());
  double max_speed = 0;
  for (std::size_t i = state_.owned_begin(); i < state_.owned_end(); ++i)
    if (state_.p.kind[i] == Kind::Fluid) {
      ++n_fluid;
      max_speed = std::max(max_speed, std::hypot(double(state_.p.vx[i]), double(state_.p.vz[i])));
    }
  const double fluid_now = fluid_mass();
  nlohmann::json mpi = nullptr;
  if (slabs_) {
    double counts[2] = {n_fluid, n_all};
    comm_.sum(counts, 2);
    n_fluid = counts[0];
    n_all = counts[1];
    max_speed = comm_.max(max_speed);
    const auto& st = slabs_->stats();
    // Per rank: time in migration + halo exchange (with the waits they imply), its share of the time loop.
    double mine[8] = {st.exchange_s, st.exchange_s / std::max(loop_wall_, 1e-12), -st.exchange_s,
                      st.exchange_s - st.mpi_s, comm_.seconds(), st.sort_s, state_.pair_pass_s, -state_.pair_pass_s};
    comm_.max(mine, 8);
    const double migrated = comm_.sum(static_cast<double>(st.migrated));
    const double ghosts = comm_.sum(st.exchanges ? st.ghosts / st.exchanges : 0.0);
    const double owned = static_cast<double>(state_.owned_end() - state_.owned_begin());
    double load[2] = {owned, -owned};
    comm_.max(load, 2);
    mpi = {{"halo_exchange_s_max", mine[0]}, {"halo_exchange_s_min", -mine[2]}, {"halo_fraction", mine[1]},
           {"halo_local_work_s_max", mine[3]}, {"mpi_calls_s_max", mine[4]}, {"cell_sort_s_max", mine[5]},
           {"pair_pass_s_max", mine[6]}, {"pair_pass_s_min", -mine[7]},
           {"force_evaluations_timed", st.exchanges},
           {"mean_ghosts_per_rank", ghosts / comm_.size()}, {"migrated", migrated}, {"rebalances", st.rebalances},
           {"rebalance_every_steps", opt_.rebalance_every}, {"final_particles_per_rank_max", load[0]},
           {"final_particles_per_rank_min", -load[1]}, {"slab_cuts", slabs_->cuts()},
           {"exchange_note", "halo_exchange_s: migration, halo packing, neighbour messages, placing the ghosts "
                             "and their cell starts, and the time-step reduction, per force evaluation; "
                             "halo_local_work_s: the part outside MPI calls (packing, copies, cell starts); "
                             "mpi_calls_s: all time inside MPI calls (also stability, gauges, output), waits included; "
                             "cell_sort_s: the cell sort of the owned particles, the one a single rank does too "
                             "(it also drops the old ghosts and finds the particles that left the slab); "
                             "pair_pass_s: the force pass over the slab and its ghosts (max/min over ranks: "
                             "the load imbalance)"}};
  }
  const std::vector<LostParticle> all_lost = gather_lost();
  if (!comm_.root()) return;
  double lost_fluid_mass = 0;
  nlohmann::json lost = nlohmann::json::array();
  for (const auto& l : all_lost) {
    if (l.kind == Kind::Fluid) lost_fluid_mass += scene_.physics.eos.rho0 * scene_.dp * scene_.dp;
    if (lost.size() < 50) lost.push_back({{"id", l.id}, {"x", l.x}, {"z", l.z}});
  }
  // Total fluid energy (kinetic + potential + elastic) from the first and last diagnostics samples; the
  // change is a fraction of the initial potential energy above the lowest fluid particle (what a closed,
  // unforced scene can at most dissipate; a gain there is a numerical energy source).
  nlohmann::json energy = nullptr;
  if (diagnostics_.size() > 0) {
    const auto& d = diagnostics_;
    const std::size_t k = d.size() - 1;
    const double e0 = d.kinetic[0] + d.potential[0] + d.elastic[0], e1 = d.kinetic[k] + d.potential[k] + d.elastic[k];
    energy = {{"initial_J_per_m", e0}, {"final_J_per_m", e1}, {"initial_potential_J_per_m", d.potential[0]},
              {"final_kinetic_J_per_m", d.kinetic[k]},
              {"change_fraction", d.potential[0] > 0 ? (e1 - e0) / d.potential[0] : 0.0}};
  }
  const double m0 = stats_.initial_fluid_mass;
  const double mass_error = m0 > 0 ? std::abs(fluid_now + lost_fluid_mass - m0) / m0 : 0;
  nlohmann::json j = {
      {"status", stats_.status},
      {"scene", scene_.name},
      {"scene_file", scene_.source},
      {"solver_version", SPH_VERSION},
      {"particles", static_cast<std::size_t>(n_all)},
      {"fluid_particles", static_cast<std::size_t>(n_fluid)},
      {"boundary_particles", n_boundary_},
      {"steps", state_.step},
      {"force_evaluations", state_.evaluations},
      {"sim_time_s", state_.t},
      {"wall_time_s", stats_.wall_time},
      {"wall_time_this_run_s", wall_this_run},
      {"time_loop_wall_s", loop_wall_},
      // Throughput of the time loop alone (set-up and the final writes excluded).
      {"particle_steps_per_s", loop_wall_ > 0 ? n_all * steps_this_run_ / loop_wall_ : 0.0},
      {"mass_error", mass_error},
      {"max_density_deviation", stats_.max_density_deviation},
      {"particles_lost", all_lost.size()},
      {"final_max_speed", max_speed},
      {"max_speed", stats_.max_speed},
      {"energy", energy},
      {"lost", lost},
      {"threads", omp_get_max_threads()},
      {"ranks", comm_.size()},
      {"mpi", mpi},
      {"restarts", stats_.restarts},
      {"restarted_from", restarted_from_},
      {"dp", scene_.dp},
      {"h", scene_.physics.h},
      {"c0", scene_.physics.eos.c0},
      {"dt_min", stats_.dt_min < 1e299 ? stats_.dt_min : 0.0},
      {"dt_max", stats_.dt_max},
      {"cfl", scene_.cfl},
      {"integrator", integrator_->name()},
      {"kernel", kernel_name(scene_.physics.kernel)},
      {"viscosity", viscosity_name(scene_.physics.viscosity)},
      {"density_diffusion", diffusion_name(scene_.physics.diffusion)},
      {"boundary", scene_.physics.boundary == BoundaryKind::Adami2012 ? "adami2012" : "dbc"},
      {"gradient_correction",
       scene_.physics.gradient_correction == GradientCorrection::BonetLok1999 ? "bonet_lok1999" : "none"},
      {"warnings", scene_.warnings},
      {"outputs", {{"gauges", gauges_.empty() ? "" : "gauges.h5"}, {"snapshots", snapshots_.count()},
                   {"xdmf", snapshots_.count() ? "particles.xdmf" : ""}}},
  };
  write_json(opt_.out_dir / "summary.json", j);
}

int Simulation::run() {
  const auto t0 = clock_type::now();
  const StopOnSignal stop_on_signal;
  if (comm_.root()) fs::create_directories(opt_.out_dir);
  if (opt_.restart) read_checkpoint();
  else initialise();
  const auto t_loop = clock_type::now();

  int code = 0;
  double last_checkpoint_wall = 0, last_progress = -1;
  const double t_end = scene_.t_end;
  while (state_.t < t_end * (1 - 1e-12)) {
    if (slabs_ && opt_.rebalance_every > 0 && state_.step > 0 && state_.step % opt_.rebalance_every == 0)
      slabs_->request_rebalance();
    const double dt_stable = stable_dt();
    const double dt = std::min(dt_stable, t_end - state_.t);
    state_.steer_wavemakers(dt);
    // Verlet keeps no start-of-step position; the overtopping count needs one (the other schemes keep x0)
    if (gauges_.counts_overtopping() && scene_.integrator == IntegratorKind::Verlet) state_.p.x0 = state_.p.x;
    integrator_->step(state_, dt);
    state_.apply_damping(dt);
    if (gauges_.counts_overtopping()) gauges_.accumulate_overtopping(state_);
    state_.t += dt;
    ++state_.step;
    ++steps_this_run_;
    stats_.dt_min = std::min(stats_.dt_min, dt_stable);
    stats_.dt_max = std::max(stats_.dt_max, dt_stable);
    last_dt_ = dt_stable;
    if (std::string why = check_stability(dt_stable); !why.empty()) {
      stats_.status = why;
      diagnostics_.sample(state_, comm_, dt_stable);  // the state that failed, for the diagnosis
      code = 3;
      break;
    }
    record_outputs(false);
    // Ranks decide together (a checkpoint is a collective) on the slowest clock and any rank's stop signal.
    double agreed[2] = {seconds_since(t0), static_cast<double>(g_stop_signal)};
    if (slabs_) comm_.max(agreed, 2);
    const double wall = agreed[0];
    const int stop_signal = static_cast<int>(agreed[1]);
    const bool ckpt_sim = scene_.checkpoint_interval > 0 && state_.t >= sched_.next_checkpoint;
    const bool ckpt_wall = scene_.checkpoint_wall_interval > 0 && wall - last_checkpoint_wall >= scene_.checkpoint_wall_interval;
    if (ckpt_sim || ckpt_wall) {
      if (scene_.checkpoint_interval > 0)
        while (sched_.next_checkpoint <= state_.t) sched_.next_checkpoint += scene_.checkpoint_interval;
      write_checkpoint();
      last_checkpoint_wall = wall;
    }
    if (opt_.progress && comm_.root() && wall - last_progress >= 0.5) {
      progress_line(wall, false);
      last_progress = wall;
    }
    if (opt_.max_steps > 0 && steps_this_run_ >= opt_.max_steps && state_.t < t_end * (1 - 1e-12)) {
      stats_.status = "interrupted: stopped after " + std::to_string(steps_this_run_) + " steps (--max-steps); restart with --restart";
      code = 4;
      break;
    }
    if (stop_signal != 0 && state_.t < t_end * (1 - 1e-12)) {
      char at[32];
      std::snprintf(at, sizeof at, "%.6g", state_.t);
      stats_.status = std::string("interrupted: ") + signal_name(stop_signal) + " at t = " + at + " s; restart with --restart";
      code = 4;
      break;
    }
  }
  const double wall = seconds_since(t0);
  loop_wall_ = seconds_since(t_loop);
  stats_.wall_time += wall;
  if (code == 0) record_outputs(true);
  if (code != 3) write_checkpoint();
  if (!gauges_.empty() && comm_.root()) write_gauges(opt_.out_dir / "gauges.h5", gauges_.series());
  if (comm_.root()) diagnostics_.write(opt_.out_dir / "diagnostics.h5");
  if (opt_.progress && comm_.root()) progress_line(wall, true);
  write_summary(wall);
  return code;
}

}  // namespace sph
