#pragma once
// Columns of a run's timeseries.csv read back by name (the design's confirmations and the
// re-analysis of finished runs under new segregation rules both read them).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace granseg {

// The named columns, each as a vector of the rows' values, in the order asked; nothing when
// the file cannot be read. Throws std::runtime_error naming the file when a column is missing
// or a field is not a number. Rows shorter than the header (a line cut by a kill) are skipped.
std::optional<std::vector<std::vector<double>>> read_timeseries_columns(const std::filesystem::path& file,
                                                                        const std::vector<std::string>& names);

}  // namespace granseg
