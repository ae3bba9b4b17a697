#pragma once
// run.until_steady: the rule that ends a double-cell run once its plateau is established.
// At checks on a schedule in the run's own steps (never wall time, so that a resumed run
// checks, and stops, at the same steps as an uninterrupted one), the compartment counter's
// segregation analysis (analyze_segregation on eps_1, exactly as summary.json's segregation
// block) is asked; the run stops when it reads
//   segregated and not still_changing  -> "plateau_segregated"
//   not segregated (resolved)           -> "resolved_not_segregated"
// and otherwise goes on to its longest duration ("max_duration"). The schedule: the first
// check at run.min_duration, then every 10 % of the time so far, each rounded to whole
// time-series rows (the series the analysis reads ends at the check's step), the last one
// before run.max_duration. It goes after the time-series writer in the observer list, so the
// row of a check's step is in the series when it looks.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/observer.hpp"

namespace granseg {

class CompartmentCounter;

class SteadyStop : public Observer {
 public:
  // Steps: of the first check (rounded up to whole rows here), of the longest run, of a row.
  SteadyStop(const CompartmentCounter& counter, std::uint64_t min_steps, std::uint64_t max_steps,
             std::uint64_t row_steps);

  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;
  void write_summary(nlohmann::json& summary) const override;
  void checkpoint(StateArchive& archive) override;

  // The step of the next check (the longest run's last step when none is left): the run loop
  // must not step past it without the check.
  std::uint64_t next_check() const { return next_; }
  bool stopped() const { return reason_ != Reason::kRunning && reason_ != Reason::kMaxDuration; }
  // "plateau_segregated", "resolved_not_segregated", "max_duration" (after finish), or "" while running.
  std::string reason() const;

  // The gap to the check after the one at `step`: 10 % of the time so far, in whole rows.
  static std::uint64_t gap_after(std::uint64_t step, std::uint64_t row_steps);

  struct Check {  // one look at the analysis; no padding, so checkpoints hold no stray bytes
    double time;
    double eps_raw;
    double correlation_time;
    std::uint32_t verdict;  // SegregationVerdict
    std::uint32_t still_changing;
    std::uint64_t blocks;
  };
  const std::vector<Check>& checks() const { return checks_; }

 private:
  enum class Reason : std::uint32_t { kRunning, kPlateauSegregated, kResolvedNotSegregated, kMaxDuration };

  const CompartmentCounter& counter_;
  std::uint64_t first_, max_, row_;
  std::uint64_t next_ = 0;
  Reason reason_ = Reason::kRunning;
  double stop_time_ = 0.0;
  std::vector<Check> checks_;
};

}  // namespace granseg
