#include <mpi.h>

#include <cstdlib>

#include "sweep/ranks.hpp"

namespace granseg {

namespace {
// mpirun (Open MPI, or a PMI/PMIx launcher) says so in the environment; a plain start does not
// pay for MPI_Init.
bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
}  // namespace

RankSession::RankSession() {
  if (!launched_by_mpirun()) return;
  int already = 0;
  MPI_Initialized(&already);
  if (!already) {
    MPI_Init(nullptr, nullptr);
    joined_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

RankSession::~RankSession() {
  if (joined_) MPI_Finalize();
}

void RankSession::barrier() const {
  if (size_ > 1) MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace granseg
