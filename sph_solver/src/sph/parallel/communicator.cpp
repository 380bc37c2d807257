#include "sph/parallel/communicator.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#ifdef SPH_WITH_MPI
#include <mpi.h>
#endif

namespace sph {

namespace {
struct Timer {
  double& acc;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~Timer() { acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

[[maybe_unused]] bool mpi_running() {
#ifdef SPH_WITH_MPI
  int up = 0, down = 0;
  MPI_Initialized(&up);
  MPI_Finalized(&down);
  return up && !down;
#else
  return false;
#endif
}

[[maybe_unused]] int checked_int(std::size_t n) {
  if (n > static_cast<std::size_t>(2147483647)) throw std::runtime_error("MPI message over 2 GiB");
  return static_cast<int>(n);
}
}  // namespace

bool Communicator::built_with_mpi() {
#ifdef SPH_WITH_MPI
  return true;
#else
  return false;
#endif
}

void Communicator::init(int* argc, char*** argv) {
#ifdef SPH_WITH_MPI
  if (!mpi_running()) MPI_Init(argc, argv);
#else
  (void)argc; (void)argv;
#endif
}

void Communicator::finalize() {
#ifdef SPH_WITH_MPI
  if (mpi_running()) MPI_Finalize();
#endif
}

void Communicator::abort(int code) {
#ifdef SPH_WITH_MPI
  if (mpi_running()) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

Communicator& Communicator::world() {
  // Asked for again if MPI came up after the first call (it never goes from one rank to several mid-run).
  static Communicator c;
#ifdef SPH_WITH_MPI
  if (c.size_ == 1 && mpi_running()) {
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  }
#endif
  return c;
}

void Communicator::sum(double* v, int n) {
  if (size_ == 1) return;
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#else
  (void)v; (void)n;
#endif
}

void Communicator::max(double* v, int n) {
  if (size_ == 1) return;
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
#else
  (void)v; (void)n;
#endif
}

void Communicator::bcast(std::string& s, int from) {
  if (size_ == 1) return;
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, from, MPI_COMM_WORLD);
  s.resize(static_cast<std::size_t>(n));
  MPI_Bcast(s.data(), checked_int(s.size()), MPI_CHAR, from, MPI_COMM_WORLD);
#else
  (void)s; (void)from;
#endif
}

void Communicator::barrier() {
#ifdef SPH_WITH_MPI
  if (size_ > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

void Communicator::exchange_neighbours(const std::vector<char>& send_left, const std::vector<char>& send_right,
                                       std::vector<char>& recv_left, std::vector<char>& recv_right) {
  recv_left.clear();
  recv_right.clear();
  if (size_ == 1) return;
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  // One round: sends go out, each receive is sized by probing the arriving message.
  const int left = rank_ > 0 ? rank_ - 1 : MPI_PROC_NULL, right = rank_ + 1 < size_ ? rank_ + 1 : MPI_PROC_NULL;
  constexpr int kGoingLeft = 2, kGoingRight = 3;
  MPI_Request rq[2];
  MPI_Isend(send_left.data(), checked_int(send_left.size()), MPI_BYTE, left, kGoingLeft, MPI_COMM_WORLD, &rq[0]);
  MPI_Isend(send_right.data(), checked_int(send_right.size()), MPI_BYTE, right, kGoingRight, MPI_COMM_WORLD, &rq[1]);
  const auto receive = [](int from, int tag, std::vector<char>& into) {
    if (from == MPI_PROC_NULL) return;
    MPI_Status st;
    MPI_Probe(from, tag, MPI_COMM_WORLD, &st);
    int n = 0;
    MPI_Get_count(&st, MPI_BYTE, &n);
    into.resize(static_cast<std::size_t>(n));
    MPI_Recv(into.data(), n, MPI_BYTE, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  };
  receive(left, kGoingRight, recv_left);
  receive(right, kGoingLeft, recv_right);
  MPI_Waitall(2, rq, MPI_STATUSES_IGNORE);
#else
  (void)send_left; (void)send_right;
#endif
}

std::vector<std::vector<char>> Communicator::all_to_all(const std::vector<std::vector<char>>& send) {
  if (size_ == 1) return send;
  std::vector<std::vector<char>> recv(static_cast<std::size_t>(size_));
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  std::vector<int> scount(size_), rcount(size_), sdisp(size_), rdisp(size_);
  std::vector<char> sbuf;
  for (int r = 0; r < size_; ++r) {
    sdisp[r] = checked_int(sbuf.size());
    scount[r] = checked_int(send[r].size());
    sbuf.insert(sbuf.end(), send[r].begin(), send[r].end());
  }
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::size_t total = 0;
  for (int r = 0; r < size_; ++r) { rdisp[r] = checked_int(total); total += rcount[r]; }
  std::vector<char> rbuf(total);
  MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_BYTE, rbuf.data(), rcount.data(), rdisp.data(),
                MPI_BYTE, MPI_COMM_WORLD);
  for (int r = 0; r < size_; ++r) recv[r].assign(rbuf.begin() + rdisp[r], rbuf.begin() + rdisp[r] + rcount[r]);
#endif
  return recv;
}

std::vector<char> Communicator::gather(const std::vector<char>& send, int to) {
  if (size_ == 1) return send;
  std::vector<char> out;
#ifdef SPH_WITH_MPI
  Timer t{seconds_};
  int n = checked_int(send.size());
  std::vector<int> counts(rank_ == to ? size_ : 0), disp(counts.size());
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, to, MPI_COMM_WORLD);
  if (rank_ == to) {
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) { disp[r] = checked_int(total); total += counts[r]; }
    out.resize(total);
  }
  MPI_Gatherv(send.data(), n, MPI_BYTE, out.data(), counts.data(), disp.data(), MPI_BYTE, to, MPI_COMM_WORLD);
#else
  (void)to;
#endif
  return out;
}

}  // namespace sph
