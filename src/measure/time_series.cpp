#include "measure/time_series.hpp"

#include <stdexcept>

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
    for (std::size_t k = 0; k < names_.size(); ++k) out_ << (k ? "," : "") << names_[k];
    out_ << '\n';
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
  }
}

}  // namespace granseg
