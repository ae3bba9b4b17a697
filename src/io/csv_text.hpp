#pragma once
// Text of a CSV field: quoted (with inner quotes doubled, RFC 4180) only when it holds a comma,
// a quote or a line break.
#include <string>
#include <vector>

namespace granseg {

inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The fields of a line split at every comma (no quoting: for granseg's own numeric tables and
// option lists); "a,,b" gives three fields, "" one empty field.
inline std::vector<std::string> split_at_commas(const std::string& line) {
  std::vector<std::string> fields;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

}  // namespace granseg
