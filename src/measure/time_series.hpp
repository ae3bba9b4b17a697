#pragma once
// timeseries.csv: one row every output interval, columns contributed by any number of
// measurements (energy budget, window counts, later compartment populations).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/observer.hpp"

namespace granseg {

class TimeSeriesColumns {
 public:
  virtual ~TimeSeriesColumns() = default;
  virtual void column_names(std::vector<std::string>& names) const = 0;
  // Values for one row; may reset per-row accumulators (e.g. a running maximum).
  virtual void sample(const System& system, std::vector<double>& values) = 0;
};

class TimeSeriesWriter : public Observer {
 public:
  // every_steps: steps between rows; path empty: keep rows in memory only.
  TimeSeriesWriter(std::uint64_t every_steps, std::filesystem::path path, std::vector<TimeSeriesColumns*> sources);

  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;
  void checkpoint(StateArchive& archive) override;
  void resume(const System& s) override;

  const std::vector<std::string>& names() const { return names_; }
  const std::vector<std::vector<double>>& rows() const { return rows_; }
  // Index of a column by name; throws if absent.
  std::size_t column(const std::string& name) const;

 private:
  void write_row(const System& s);

  std::uint64_t every_;
  std::filesystem::path path_;
  std::vector<TimeSeriesColumns*> sources_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> rows_;
  std::vector<double> scratch_;
  std::ofstream out_;
  std::uint64_t last_row_step_ = UINT64_MAX;
  std::uint64_t bytes_written_ = 0;  // of the file, flushed at each checkpoint
};

}  // namespace granseg
