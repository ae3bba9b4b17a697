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

}  // namespace granseg
