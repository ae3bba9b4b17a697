#include "measure/snapshot_writer.hpp"

#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "engine/system.hpp"
#include "io/atomic_file.hpp"
#include "io/state_archive.hpp"
#include "io/vtk_writer.hpp"

namespace granseg {
namespace {
std::filesystem::path index_path(const std::filesystem::path& dir) { return dir / "snapshots" / "snapshot_index.csv"; }
}  // namespace

SnapshotWriter::SnapshotWriter(std::uint64_t every_steps, std::filesystem::path dir)
    : every_(every_steps ? every_steps : 1), dir_(std::move(dir)) {}

void SnapshotWriter::start(const System& s) {
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "snapshots", ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create snapshot directory '{}': {}", (dir_ / "snapshots").string(), ec.message()));
  const auto index = index_path(dir_);
  std::ofstream f(index, std::ios::trunc);
  if (!f) throw std::runtime_error(fmt::format("cannot write snapshot index '{}'", index.string()));
  f << "index,time,file\n";
  f.close();
  if (!f) throw std::runtime_error(fmt::format("error writing snapshot index '{}'", index.string()));
  count_ = 0;
  last_step_ = UINT64_MAX;
  write(s);
}

void SnapshotWriter::after_step(const System& s) {
  if (s.step_count() % every_ == 0 && s.step_count() != last_step_) write(s);
}

void SnapshotWriter::finish(const System& s) {
  if (s.step_count() != last_step_) write(s);
}

void SnapshotWriter::write(const System& s) {
  const std::string rel = fmt::format("snapshots/snapshot_{:06d}.vtk", count_);
  write_vtk_particles(dir_ / rel, s.snapshot(), s.time());
  // Reopened and closed per row so that the index on disk is complete up to the last snapshot
  // even if the run is killed, and only lists snapshots that exist.
  const auto index = index_path(dir_);
  std::ofstream f(index, std::ios::app);
  if (!f) throw std::runtime_error(fmt::format("cannot append to snapshot index '{}'", index.string()));
  f << fmt::format("{},{:.17g},{}\n", count_, s.time(), rel);
  f.close();
  if (!f) throw std::runtime_error(fmt::format("error writing snapshot index '{}'", index.string()));
  last_step_ = s.step_count();
  ++count_;
}

void SnapshotWriter::checkpoint(StateArchive& a) {
  a.field("snapshots.count", count_);
  a.field("snapshots.last_step", last_step_);
}

void SnapshotWriter::resume(const System&) {
  // The index keeps the snapshots taken up to the checkpoint; later ones (the run went on
  // before it was killed) are written again, identically, as the run repeats those steps.
  const auto index = index_path(dir_);
  std::ifstream in(index);
  if (!in) throw CheckpointError(fmt::format("cannot read snapshot index '{}'", index.string()));
  std::string kept, line;
  for (std::uint64_t k = 0; k <= count_ && std::getline(in, line); ++k) kept += line + "\n";  // header + count_ rows
  in.close();
  write_file_atomic(index, kept);
}

}  // namespace granseg
