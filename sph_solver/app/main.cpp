// sph: command-line front end of the SPH solver.
//   sph run SCENE.toml --out DIR [--set section.key=value ...] [--threads N] [--restart] [--max-steps N]
//   sph check SCENE.toml [--set ...]     validate a scene and print what it would build
// Under MPI: mpirun -np N sph run ... splits the domain into N x-slabs (one rank each). Built with MPI it
// still runs without mpirun, as one rank.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "sph/boundaries/geometry.hpp"
#include "sph/io/hdf5_file.hpp"
#include "sph/parallel/communicator.hpp"
#include "sph/scene/scene.hpp"
#include "sph/sim/simulation.hpp"

namespace {

constexpr const char* kUsage =
    "usage: sph run SCENE.toml --out DIR [--set section.key=value ...] [--threads N] [--restart] [--max-steps N] [--no-progress]\n"
    "                                     [--rebalance-every STEPS]   (MPI: re-cut slabs, default 100, 0 = never)\n"
    "       sph check SCENE.toml [--set section.key=value ...]\n"
    "       sph --version\n";

int usage_error(const std::string& msg) {
  if (!sph::Communicator::world().root()) return 1;
  std::fprintf(stderr, "sph: %s\n%s", msg.c_str(), kUsage);
  return 1;
}

bool progress_wanted() {
  const char* ci = std::getenv("CI");
  const bool in_ci = ci && *ci && std::strcmp(ci, "false") != 0 && std::strcmp(ci, "0") != 0;
  return isatty(STDERR_FILENO) && !in_ci;
}

}  // namespace

int run_main(int argc, char** argv);

// MPI start-up costs about 0.4 s of wall time: `sph check` (which the workflows run before every stage),
// --version and --help do without it unless an MPI launcher started them.
bool needs_mpi(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "run") == 0) return true;
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(var)) return true;
  return false;
}

int main(int argc, char** argv) {
  const bool mpi = needs_mpi(argc, argv);
  if (mpi) sph::Communicator::init(&argc, &argv);
  const int code = run_main(argc, argv);
  // Rank 0 may still be writing when the others are done; mpirun stops every rank once one exits non-zero.
  if (mpi) {
    sph::Communicator::world().barrier();
    sph::Communicator::finalize();
  }
  return code;
}

int run_main(int argc, char** argv) {
  sph::Communicator& comm = sph::Communicator::world();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usage_error("no command");
  if (args[0] == "--version") {
    if (comm.root()) std::printf("sph %s (%s)\n", SPH_VERSION, sph::Communicator::built_with_mpi() ? "MPI" : "no MPI");
    return 0;
  }
  if (args[0] == "--help" || args[0] == "-h") { std::printf("%s", kUsage); return 0; }
  const std::string command = args[0];
  if (command != "run" && command != "check") return usage_error("unknown command '" + command + "'");
  if (args.size() < 2) return usage_error("missing SCENE.toml");

  std::string scene_path = args[1];
  std::vector<std::string> overrides;
  sph::RunOptions opt;
  opt.progress = progress_wanted();
  bool have_out = false;
  for (std::size_t i = 2; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(std::string(flag) + " needs a value");
      return args[++i];
    };
    try {
      if (a == "--out") { opt.out_dir = value("--out"); have_out = true; }
      else if (a == "--set") overrides.push_back(value("--set"));
      else if (a == "--threads") opt.threads = std::stoi(value("--threads"));
      else if (a == "--max-steps") opt.max_steps = std::stol(value("--max-steps"));
      else if (a == "--rebalance-every") opt.rebalance_every = std::stol(value("--rebalance-every"));
      else if (a == "--restart") opt.restart = true;
      else if (a == "--no-progress") opt.progress = false;
      else return usage_error("unknown option '" + a + "'");
    } catch (const std::invalid_argument& e) {
      return usage_error(std::string("bad value: ") + e.what());
    } catch (const std::out_of_range&) {
      return usage_error("value out of range for " + a);
    }
  }
  if (opt.threads < 0) return usage_error("--threads must be >= 0");
  if (opt.rebalance_every < 0) return usage_error("--rebalance-every must be >= 0");
  // Scene errors are found alike on every rank, which all stop; rank 0 says why. Any other failure may be
  // one rank's alone, and the others would wait for it in a collective: it stops every rank.
  const auto fail = [&](const char* what, const char* msg, int code) {
    if (comm.size() == 1) { std::fprintf(stderr, "sph: %s%s\n", what, msg); return code; }
    std::fprintf(stderr, "sph: rank %d: %s%s\n", comm.rank(), what, msg);
    std::fflush(stderr);
    sph::Communicator::abort(code);
  };

  try {
    sph::Scene scene = sph::load_scene(scene_path, overrides);
    if (command == "check" && comm.root()) {
      const sph::BuiltParticles built = sph::build_particles(scene);
      std::printf("%s: ok: %zu fluid + %zu boundary particles, dp = %g m, h = %g m, c0 = %g m/s\n", scene_path.c_str(),
                  built.n_fluid, built.n_boundary, scene.dp, static_cast<double>(scene.physics.h),
                  static_cast<double>(scene.physics.eos.c0));
      return 0;
    }
    if (command == "check") return 0;
    if (!have_out) return usage_error("run needs --out DIR");
    sph::Simulation sim(std::move(scene), opt);
    const int code = sim.run();
    if (code == 3 && comm.root()) std::fprintf(stderr, "sph: %s\n", sim.stats().status.c_str());
    return code;
  } catch (const sph::SceneError& e) {
    if (comm.root()) std::fprintf(stderr, "sph: scene error: %s\n", e.what());
    return 2;
  } catch (const sph::IoError& e) {
    return fail("i/o error: ", e.what(), 5);
  } catch (const std::exception& e) {
    return fail("error: ", e.what(), 6);
  }
}
