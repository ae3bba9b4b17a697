#include <sstream>

#include <fmt/format.h>

#include "config/config.hpp"

namespace granseg {

namespace {
// Spaces around the key and the value, as in a TOML file ('run.duration = 5'), are allowed.
std::string trimmed(const std::string& v) {
  const auto b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
}
}  // namespace

std::string override_key(const std::string& assignment) { return trimmed(assignment.substr(0, assignment.find('='))); }

void apply_override(toml::table& table, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("", fmt::format("--set '{}': expected section.key=value", assignment));
  const std::string path = override_key(assignment);
  const std::string text = trimmed(assignment.substr(eq + 1));
  if (path.empty()) throw ConfigError("", fmt::format("--set '{}': expected section.key=value", assignment));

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
