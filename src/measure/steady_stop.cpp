#include "measure/steady_stop.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/state_archive.hpp"
#include "measure/compartment_counter.hpp"

namespace granseg {
namespace {
std::uint64_t round_up(std::uint64_t n, std::uint64_t unit) { return (n + unit - 1) / unit * unit; }
}  // namespace

SteadyStop::SteadyStop(const CompartmentCounter& counter, std::uint64_t min_steps, std::uint64_t max_steps,
                       std::uint64_t row_steps)
    : counter_(counter), first_(round_up(min_steps, std::max<std::uint64_t>(row_steps, 1))), max_(max_steps),
      row_(std::max<std::uint64_t>(row_steps, 1)) {}

std::uint64_t SteadyStop::gap_after(std::uint64_t step, std::uint64_t row_steps) {
  const auto rows = std::llround(0.1 * static_cast<double>(step) / static_cast<double>(row_steps));
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(rows)) * row_steps;
}

void SteadyStop::start(const System&) {
  next_ = std::min(first_, max_);
  reason_ = Reason::kRunning;
  checks_.clear();
}

void SteadyStop::after_step(const System& s) {
  if (s.step_count() != next_ || next_ >= max_ || reason_ != Reason::kRunning) return;
  const SegregationResult r = counter_.segregation();
  checks_.push_back({s.time(), r.eps_raw, r.correlation_time, static_cast<std::uint32_t>(r.verdict),
                     r.still_changing ? 1u : 0u, r.blocks});
  if (r.verdict == SegregationVerdict::segregated && !r.still_changing) {
    reason_ = Reason::kPlateauSegregated;
  } else if (r.verdict == SegregationVerdict::not_segregated) {
    reason_ = Reason::kResolvedNotSegregated;
  } else {
    next_ = std::min(max_, next_ + gap_after(next_, row_));
    return;
  }
  stop_time_ = s.time();
}

void SteadyStop::finish(const System& s) {
  if (reason_ == Reason::kRunning) {
    reason_ = Reason::kMaxDuration;
    stop_time_ = s.time();
  }
}

std::string SteadyStop::reason() const {
  switch (reason_) {
    case Reason::kPlateauSegregated: return "plateau_segregated";
    case Reason::kResolvedNotSegregated: return "resolved_not_segregated";
    case Reason::kMaxDuration: return "max_duration";
    case Reason::kRunning: break;
  }
  return "";
}

void SteadyStop::write_summary(nlohmann::json& summary) const {
  nlohmann::json checks = nlohmann::json::array();
  for (const Check& c : checks_) {
    checks.push_back({{"time", c.time},
                      {"verdict", to_string(static_cast<SegregationVerdict>(c.verdict))},
                      {"still_changing", c.still_changing != 0},
                      {"eps_raw", c.eps_raw},
                      {"correlation_time", c.correlation_time},
                      {"blocks", c.blocks}});
  }
  summary["stop"] = {{"reason", reason()}, {"time", stop_time_}, {"checks", checks}};
}

void SteadyStop::checkpoint(StateArchive& a) {
  a.field("steady_stop.next", next_);
  a.field("steady_stop.reason", reason_);
  a.field("steady_stop.time", stop_time_);
  a.field("steady_stop.checks", checks_);
}

}  // namespace granseg
