#include "app/mpi_job.h"
#include "core/util/error.h"

#include <mpi.h>

#include <chrono>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

namespace pac {

MpiJob::MpiJob() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw ResourceError("--mpi: MPI_Init failed");
    owner_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  uncaught_ = std::uncaught_exceptions();
}

MpiJob::~MpiJob() {
  if (!owner_ || std::uncaught_exceptions() > uncaught_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

std::vector<double> MpiJob::Costs(const std::vector<CostQuery>& queries,
                                  const std::function<std::vector<double>(const std::vector<CostQuery>&)>& local,
                                  const std::atomic<bool>& local_cancel, std::atomic<bool>& cancelled, int width) const {
  const auto n = static_cast<long long>(queries.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const long long first = n * r / size_, last = n * (r + 1) / size_;
    displs[static_cast<std::size_t>(r)] = static_cast<int>(first * width);
    counts[static_cast<std::size_t>(r)] = static_cast<int>((last - first) * width);
  }
  const auto first = static_cast<std::size_t>(displs[static_cast<std::size_t>(rank_)] / width);
  const auto mine_n = static_cast<std::size_t>(counts[static_cast<std::size_t>(rank_)] / width);
  const std::vector<CostQuery> mine(queries.begin() + static_cast<std::ptrdiff_t>(first),
                                    queries.begin() + static_cast<std::ptrdiff_t>(first + mine_n));
  std::vector<double> local_costs = mine.empty() ? std::vector<double>{} : local(mine);
  // A cancelled block's missing costs: NaN, which no bound counts (every rank stops anyway).
  local_costs.resize(mine_n * static_cast<std::size_t>(width), std::numeric_limits<double>::quiet_NaN());
  int stop = local_cancel.load() ? 1 : 0, any = 0;
  MPI_Allreduce(&stop, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  std::vector<double> all(static_cast<std::size_t>(n * width));
  MPI_Allgatherv(local_costs.data(), counts[static_cast<std::size_t>(rank_)], MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
                 MPI_COMM_WORLD);
  if (any != 0) cancelled = true;
  return all;
}

int MpiJob::ShareFromRoot(int value) const {
  MPI_Request request;
  MPI_Ibcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD, &request);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done != 0) return value;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void AbortMpiJob(int code) {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised != 0 && finalised == 0) MPI_Abort(MPI_COMM_WORLD, code);
}

}  // namespace pac
