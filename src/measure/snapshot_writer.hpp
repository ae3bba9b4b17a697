#pragma once
// Every `interval` seconds of simulated time (and at t = 0 and at the end) a VTK snapshot
// DIR/snapshots/snapshot_NNNNNN.vtk; snapshot_index.csv lists index,time,file.
#include <cstdint>
#include <filesystem>

#include "engine/observer.hpp"

namespace granseg {

class SnapshotWriter : public Observer {
 public:
  // every_steps: steps between snapshots; dir: the run directory.
  SnapshotWriter(std::uint64_t every_steps, std::filesystem::path dir);

  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;

  std::uint64_t written() const { return count_; }

  void checkpoint(StateArchive& archive) override;
  void resume(const System& s) override;

 private:
  void write(const System& s);
  std::uint64_t every_;
  std::filesystem::path dir_;
  std::uint64_t count_ = 0;
  std::uint64_t last_step_ = UINT64_MAX;
};

}  // namespace granseg
