#include "flux/flux_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "analysis/block_average.hpp"
#include "io/atomic_file.hpp"

namespace granseg {
namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream s(line);
  while (std::getline(s, field, ',')) {
    const auto a = field.find_first_not_of(" \t\r");
    const auto b = field.find_last_not_of(" \t\r");
    out.push_back(a == std::string::npos ? std::string() : field.substr(a, b - a + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

const std::vector<FluxPoint>& FluxTable::of(const std::string& window) const {
  const auto it = points.find(window);
  if (it == points.end()) {
    std::string known;
    for (const auto& w : windows) known += (known.empty() ? "" : ", ") + w;
    throw FluxTableError(fmt::format("no window '{}' in the flux table (it has: {})", window, known));
  }
  return it->second;
}

FluxTable parse_flux_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const auto fail = [&](const std::string& why) -> FluxTableError {
    return FluxTableError(fmt::format("{} line {}: {}", source, line_no, why));
  };
  // Header: the four columns in any order; others are ignored.
  int col_n = -1, col_window = -1, col_rate = -1, col_err = -1;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto names = split_fields(line);
    columns = names.size();
    for (std::size_t c = 0; c < names.size(); ++c) {
      const int ci = static_cast<int>(c);
      if (names[c] == "N") col_n = ci;
      else if (names[c] == "window") col_window = ci;
      else if (names[c] == "rate") col_rate = ci;
      else if (names[c] == "rate_stderr") col_err = ci;
    }
    if (col_n < 0 || col_window < 0 || col_rate < 0 || col_err < 0) {
      throw fail("the header must name the columns N, window, rate, rate_stderr; got '" + line + "'");
    }
    break;
  }
  if (columns == 0) throw FluxTableError(source + ": empty file (expected a header N,window,rate,rate_stderr)");

  FluxTable table;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split_fields(line);
    if (f.size() != columns) throw fail(fmt::format("expected {} fields, got {}", columns, f.size()));
    const auto number = [&](int col, const char* what) {
      const std::string& s = f[static_cast<std::size_t>(col)];
      double v = 0.0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
        throw fail(fmt::format("{} '{}' is not a finite number", what, s));
      }
      return v;
    };
    const double n = number(col_n, "N");
    if (n < 0 || n != std::floor(n) || n > 1e9) throw fail(fmt::format("N = {} is not a whole number >= 0", f[static_cast<std::size_t>(col_n)]));
    FluxPoint p;
    p.n = static_cast<std::int64_t>(n);
    p.rate = number(col_rate, "rate");
    p.rate_stderr = number(col_err, "rate_stderr");
    if (p.rate < 0) throw fail(fmt::format("rate {} is negative", p.rate));
    if (p.rate_stderr < 0) throw fail(fmt::format("rate_stderr {} is negative", p.rate_stderr));
    // F(0) = 0 is a valid point (an empty cell has no collisions), and only that.
    if (p.n == 0 && p.rate != 0) throw fail(fmt::format("rate {} at N = 0: an empty cell has no collisions, F(0) = 0", p.rate));
    const std::string& window = f[static_cast<std::size_t>(col_window)];
    if (window.empty()) throw fail("empty window name");
    auto& list = table.points[window];
    if (list.empty()) table.windows.push_back(window);
    if (std::any_of(list.begin(), list.end(), [&](const FluxPoint& q) { return q.n == p.n; })) {
      throw fail(fmt::format("a second row for window '{}' at N = {}", window, p.n));
    }
    list.push_back(p);
  }
  if (table.windows.empty()) throw FluxTableError(source + ": no data rows after the header");
  for (auto& [w, list] : table.points) {
    std::sort(list.begin(), list.end(), [](const FluxPoint& a, const FluxPoint& b) { return a.n < b.n; });
  }
  return table;
}

FluxTable read_flux_csv(const std::filesystem::path& file) {
  const auto text = read_whole_file(file);
  if (!text) throw FluxTableError("cannot read " + file.string());
  return parse_flux_csv(*text, file.string());
}

std::string flux_csv_text(const FluxTable& table) {
  std::string out = "N,window,rate,rate_stderr\n";
  for (const auto& w : table.windows) {
    for (const auto& p : table.points.at(w)) out += fmt::format("{},{},{:.9g},{:.9g}\n", p.n, w, p.rate, p.rate_stderr);
  }
  return out;
}

FluxTable flux_table_from_runs(const std::vector<std::pair<std::int64_t, std::vector<nlohmann::json>>>& runs) {
  FluxTable table;
  for (const auto& [n, summaries] : runs) {
    std::map<std::string, std::vector<std::pair<double, double>>> per_window;  // (rate, stderr) per run
    for (const auto& s : summaries) {
      for (const auto& w : s.at("virtual_windows")) {
        const std::string name = w.at("name").get<std::string>();
        if (!table.points.count(name)) table.windows.push_back(name);
        table.points[name];
        per_window[name].emplace_back(w.at("rate").get<double>(), w.at("rate_stderr").get<double>());
      }
    }
    for (auto& [name, values] : per_window) {
      std::vector<double> rates;
      double se2 = 0.0;
      for (const auto& [r, e] : values) {
        rates.push_back(r);
        se2 += e * e;
      }
      const MeanWithError between = block_mean(rates);  // standard error 0 for one run
      const double within = std::sqrt(se2) / static_cast<double>(rates.size());
      table.points[name].push_back({n, between.mean, std::max(within, between.standard_error)});
    }
  }
  for (auto& [name, list] : table.points)
    std::sort(list.begin(), list.end(), [](const FluxPoint& a, const FluxPoint& b) { return a.n < b.n; });
  return table;
}

}  // namespace granseg
