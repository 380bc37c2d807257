#pragma once
// The one place that talks to MPI. Built without MPI (SPH_WITH_MPI off), or run without mpirun and
// without MPI_Init (unit tests), it is a communicator of one rank whose collectives return their input,
// so the rest of the solver is written once for both builds.
#include <cstddef>
#include <string>
#include <vector>

namespace sph {

class Communicator {
 public:
  // MPI_Init when the build has MPI (a plain `sph run` without mpirun is a singleton of one rank).
  static void init(int* argc, char*** argv);
  static void finalize();
  // Stops every rank (an exception on one rank would leave the others waiting in a collective).
  [[noreturn]] static void abort(int code);
  static Communicator& world();
  static bool built_with_mpi();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // Element-wise reductions over all ranks, in place.
  void sum(double* v, int n);
  void max(double* v, int n);
  double sum(double v) { sum(&v, 1); return v; }
  double max(double v) { max(&v, 1); return v; }
  void bcast(std::string& s, int from);
  void barrier();

  // Exchange with the ranks on either side (rank - 1, rank + 1; none at the ends): send_left goes to
  // rank - 1 and arrives there as its recv_right, and so on. Sizes travel first, so buffers of any length.
  void exchange_neighbours(const std::vector<char>& send_left, const std::vector<char>& send_right,
                           std::vector<char>& recv_left, std::vector<char>& recv_right);
  // send[r] goes to rank r; returns what every rank sent to this one, by source rank.
  std::vector<std::vector<char>> all_to_all(const std::vector<std::vector<char>>& send);
  // Concatenation of every rank's buffer on rank `to` (in rank order); empty elsewhere.
  std::vector<char> gather(const std::vector<char>& send, int to = 0);

  // Seconds spent inside the calls above (communication and the waits they imply).
  double seconds() const { return seconds_; }

 private:
  int rank_ = 0, size_ = 1;
  double seconds_ = 0;
};

}  // namespace sph
