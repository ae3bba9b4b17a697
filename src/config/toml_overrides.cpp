#include <sstream>

#include <fmt/format.h>

#include "config/config.hpp"

namespace granseg {

void apply_override(toml::table& table, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("", fmt::format("--set '{}': expected section.key=value", assignment));
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);

  // Read the value as TOML; a bare word (--set cell.kind=single) is taken as a string.
  toml::table holder;
  try {
    holder = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    holder = toml::table{};
    holder.insert("v", text);
  }

  set_at_path(table, path, std::move(*holder.get("v")), fmt::format("--set '{}': ", assignment));
}

void set_at_path(toml::table& table, const std::string& path, toml::node&& value, const std::string& context) {
  toml::table* t = &table;
  std::size_t begin = 0;
  for (;;) {
    const auto dot = path.find('.', begin);
    const std::string key = path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (key.empty()) throw ConfigError(path, context + "empty key component");
    if (dot == std::string::npos) {
      t->insert_or_assign(key, std::move(value));
      return;
    }
    auto [it, inserted] = t->insert(key, toml::table{});
    (void)inserted;
    t = it->second.as_table();
    if (!t) throw ConfigError(path, fmt::format("{}'{}' is not a table", context, key));
    begin = dot + 1;
  }
}

toml::table read_toml_file(const std::filesystem::path& file, const std::string& key) {
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(key, fmt::format("{}: TOML syntax error at line {}, column {}: {}", file.string(),
                                       e.source().begin.line, e.source().begin.column, e.description()));
  }
}

std::string toml_value_text(const toml::node& node) {
  if (const auto* str = node.as_string()) {
    std::string out = "\"";
    for (char c : str->get()) {
      if (c == '"' || c == '\\') out += '\\';
      if (static_cast<unsigned char>(c) < 0x20) {
        out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
        continue;
      }
      out += c;
    }
    return out + "\"";
  }
  if (const auto* f = node.as_floating_point()) {
    // Shortest text that reads back to the same double, kept a float for TOML (10 -> 10.0).
    std::string text = fmt::format("{}", f->get());
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    return text;
  }
  std::ostringstream s;
  node.visit([&](const auto& v) { s << v; });  // integers, booleans, arrays: TOML's own syntax
  return s.str();
}

}  // namespace granseg
