#pragma once
// Scale-out over MPI (OpenMPI) for the rollouts: train-posterior --mpi,
// bound --posterior --mpi, and pipeline --mpi, which runs those two stages on
// every rank and the others on rank 0. Every rank runs the same program on the same
// files; a batch of rollouts is split into contiguous blocks, one per rank
// (each rank's RolloutPool uses its --threads), and the costs are gathered
// in order on every rank, so each rank computes the same gradient and
// bounds from the same numbers as a single process would. Rank 0 alone
// writes files and prints.
#include <atomic>
#include <functional>
#include <vector>

#include "core/pacbayes/nes.h"

namespace pac {

class MpiJob {
 public:
  MpiJob();   // MPI_Init (a singleton job without mpirun), unless a job is already open
  // MPI_Finalize by the job that began MPI (a verb's job inside the
  // pipeline's leaves it open); not while an error unwinds, as the other ranks
  // may be waiting for this one in a collective: main reports it and
  // AbortMpiJob ends them.
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // The costs of all `queries` (`width` numbers per query, e.g. the bound's
  // cost and failure): this rank computes its block with `local`, and the
  // blocks are gathered in order on every rank. `cancelled` is set on every
  // rank if any rank's `local_cancel` was set (every rank then stops at the
  // same point). A block a cancelled rank did not finish reads as NaN, never
  // as a number a bound could count.
  std::vector<double> Costs(const std::vector<CostQuery>& queries,
                            const std::function<std::vector<double>(const std::vector<CostQuery>&)>& local,
                            const std::atomic<bool>& local_cancel, std::atomic<bool>& cancelled, int width = 1) const;

  // Rank 0's `value` on every rank. The others wait without spinning a core
  // (a test every 20 ms): in the pipeline they wait through rank 0's serial
  // stages, possibly on rank 0's own node.
  int ShareFromRoot(int value) const;

 private:
  int rank_ = 0, size_ = 1;
  int uncaught_ = 0;  // std::uncaught_exceptions() when the job began
  bool owner_ = false;  // this job called MPI_Init
};

// Ends every rank of the MPI job this process is in, with exit code `code`
// (an error here, which the others would otherwise wait for); nothing when
// MPI is not running.
void AbortMpiJob(int code);

}  // namespace pac
