#include "io/timeseries_csv.hpp"

#include <algorithm>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/csv_text.hpp"

namespace granseg {

std::optional<std::vector<std::vector<double>>> read_timeseries_columns(const std::filesystem::path& file,
                                                                        const std::vector<std::string>& names) {
  const auto text = read_whole_file(file);
  if (!text) return std::nullopt;
  std::vector<std::vector<double>> columns(names.size());
  std::vector<std::size_t> index;
  std::size_t width = 0, line_no = 0;
  for (std::size_t start = 0; start < text->size();) {
    auto end = text->find('\n', start);
    if (end == std::string::npos) end = text->size();
    const std::vector<std::string> fields = split_at_commas(text->substr(start, end - start));
    start = end + 1;
    if (line_no++ == 0) {
      width = fields.size();
      for (const auto& name : names) {
        const auto it = std::find(fields.begin(), fields.end(), name);
        if (it == fields.end()) throw std::runtime_error(file.string() + " has no column " + name);
        index.push_back(static_cast<std::size_t>(it - fields.begin()));
      }
      continue;
    }
    if (fields.size() < width) continue;
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::string& f = fields[index[k]];
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(f, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != f.size()) {
        throw std::runtime_error(file.string() + ", line " + std::to_string(line_no) + ": column " + names[k] +
                                 " holds '" + f + "', not a number");
      }
      columns[k].push_back(v);
    }
  }
  return columns;
}

}  // namespace granseg
