#pragma once
// The measured flux function: for each virtual window, the steady collision rate F(N) [1/s]
// at the particle counts N of a `granseg flux` scan, with its block standard error.
// On disk: flux.csv with the columns N, window, rate, rate_stderr (one row per N and window).
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace granseg {

struct FluxPoint {
  std::int64_t n = 0;
  double rate = 0.0;
  double rate_stderr = 0.0;
};

struct FluxTable {
  std::vector<std::string> windows;                    // in order of first appearance
  std::map<std::string, std::vector<FluxPoint>> points;  // per window, sorted by N

  const std::vector<FluxPoint>& of(const std::string& window) const;
};

// A malformed flux.csv; the message names the file and line.
class FluxTableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

FluxTable read_flux_csv(const std::filesystem::path& file);
FluxTable parse_flux_csv(const std::string& text, const std::string& source_name);
std::string flux_csv_text(const FluxTable& table);

// The table from finished single-cell runs: per particle count, the summary.json of each of its
// runs (seeds). The rate is the mean over the runs; its standard error is the larger of the
// scatter between runs (standard error of the mean, two runs or more) and the runs' own block
// errors combined (sqrt(sum se^2) / n), so that one seed still gets an error bar.
FluxTable flux_table_from_runs(const std::vector<std::pair<std::int64_t, std::vector<nlohmann::json>>>& runs);

}  // namespace granseg
