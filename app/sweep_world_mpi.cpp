// The MPI build (-DTRAJOPT_MPI=ON): under mpirun the sweep's cases are split over the ranks.
#include <mpi.h>

#include <cstdlib>

#include "sweep_world.hpp"

namespace trajopt::app {
namespace {

class MpiWorld final : public SweepWorld {
 public:
  MpiWorld() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiWorld() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void barrier() override { MPI_Barrier(MPI_COMM_WORLD); }
  int max_over_ranks(int v) override {
    int out = v;
    MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
};

// Started by an MPI launcher (Open MPI's mpirun, or a PMI/PMIx one such as srun).
bool under_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

std::unique_ptr<SweepWorld> make_sweep_world() {
  if (under_mpi_launcher()) return std::make_unique<MpiWorld>();
  return std::make_unique<SweepWorld>();
}

}  // namespace trajopt::app
