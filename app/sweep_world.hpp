#pragma once
// The processes a sweep is split over: one (the default build) or the ranks of an MPI job
// (built with -DTRAJOPT_MPI=ON and started by mpirun). Rank r runs the cases i with
// i % size == r; rank 0 writes the plan before and merges cases.csv after.
#include <memory>

namespace trajopt::app {

class SweepWorld {
 public:
  virtual ~SweepWorld() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  virtual void barrier() {}
  virtual int max_over_ranks(int v) { return v; }
};

// MPI when this binary has it and runs under mpirun (MPI_Init only then), else one process.
std::unique_ptr<SweepWorld> make_sweep_world();

}  // namespace trajopt::app
