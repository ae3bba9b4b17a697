#include "measure/time_series.hpp"

#include <stdexcept>

#include "io/state_archive.hpp"

#include <fmt/format.h>

#include "engine/system.hpp"

namespace granseg {

TimeSeriesWriter::TimeSeriesWriter(std::uint64_t every_steps, std::filesystem::path path,
                                   std::vector<TimeSeriesColumns*> sources)
    : every_(every_steps ? every_steps : 1), path_(std::move(path)), sources_(std::move(sources)) {
  names_.push_back("t");
  for (auto* s : sources_) s->column_names(names_);
}

std::size_t TimeSeriesWriter::column(const std::string& name) const {
  for (std::size_t k = 0; k < names_.size(); ++k)
    if (names_[k] == name) return k;
  throw std::out_of_range("timeseries has no column " + name);
}

void TimeSeriesWriter::start(const System& s) {
  if (!path_.empty()) {
    out_.open(path_);
    if (!out_) throw std::runtime_error("cannot write " + path_.string());
    std::string header;
    for (std::size_t k = 0; k < names_.size(); ++k) header += (k ? "," : "") + names_[k];
    out_ << header << '\n';
    bytes_written_ = header.size() + 1;
  }
  write_row(s);
}

void TimeSeriesWriter::after_step(const System& s) {
  if (s.step_count() % every_ == 0) write_row(s);
}

void TimeSeriesWriter::finish(const System& s) {
  if (s.step_count() != last_row_step_) write_row(s);
  if (out_.is_open()) out_.flush();
}

void TimeSeriesWriter::write_row(const System& s) {
  scratch_.clear();
  scratch_.push_back(s.time());
  for (auto* src : sources_) src->sample(s, scratch_);
  rows_.push_back(scratch_);
  last_row_step_ = s.step_count();
  if (out_.is_open()) {
    std::string line;
    for (std::size_t k = 0; k < scratch_.size(); ++k) line += fmt::format("{}{:.10g}", k ? "," : "", scratch_[k]);
    out_ << line << '\n';
    bytes_written_ += line.size() + 1;
  }
}

void TimeSeriesWriter::checkpoint(StateArchive& a) {
  a.expect("timeseries.columns", static_cast<std::uint64_t>(names_.size()));
  // Rows flattened: they all have one value per column.
  std::vector<double> flat;
  if (!a.reading()) {
    flat.reserve(rows_.size() * names_.size());
    for (const auto& r : rows_) flat.insert(flat.end(), r.begin(), r.end());
    if (out_.is_open()) {
      out_.flush();  // the checkpoint's byte count must be on disk before the checkpoint is
      if (!out_) throw std::runtime_error("error writing " + path_.string());
    }
  }
  a.field("timeseries.rows", flat);
  a.field("timeseries.last_row_step", last_row_step_);
  a.field("timeseries.bytes", bytes_written_);
  if (a.reading()) {
    if (flat.size() % names_.size() != 0) throw CheckpointError("checkpoint: time series rows of the wrong width");
    rows_.clear();
    for (std::size_t k = 0; k < flat.size(); k += names_.size())
      rows_.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(k),
                         flat.begin() + static_cast<std::ptrdiff_t>(k + names_.size()));
  }
}

void TimeSeriesWriter::resume(const System&) {
  if (path_.empty()) return;
  // Rows written after the checkpoint (the run went on before it was killed) are cut off;
  // they are written again, identically, as the run repeats those steps.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path_, ec);
  if (ec || size < bytes_written_) {
    throw CheckpointError(fmt::format("{} holds {} bytes, fewer than the {} the checkpoint wrote", path_.string(),
                                      ec ? 0 : size, bytes_written_));
  }
  std::filesystem::resize_file(path_, bytes_written_);
  out_.open(path_, std::ios::app);
  if (!out_) throw std::runtime_error("cannot append to " + path_.string());
}

}  // namespace granseg
