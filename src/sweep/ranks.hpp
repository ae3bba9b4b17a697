#pragma once
// The processes of a sweep: one, or the ranks of an MPI job when granseg runs under mpirun
// (built with Open MPI). Everything MPI-specific is in ranks_mpi.cpp; ranks_single.cpp stands
// in where granseg is built without MPI.
#include <functional>

namespace granseg {

class RankSession {
 public:
  // Joins the MPI job if the process was started by mpirun (MPI_Init), else is a single rank.
  RankSession();
  ~RankSession();  // MPI_Finalize when it joined
  RankSession(const RankSession&) = delete;
  RankSession& operator=(const RankSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  void barrier() const;  // all ranks wait for each other (nothing with a single rank)

 private:
  int rank_ = 0, size_ = 1;
  bool joined_ = false;
};

}  // namespace granseg
