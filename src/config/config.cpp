#include "config/config.hpp"

#include "core/build_info.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "config/config_schema.hpp"

namespace granseg {
namespace {

// The top-level table config.toml writes the derived values into.
constexpr const char* kDerivedTable = "derived";

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : path) {
    if (ch == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string rule_text(const Rule& r) {
  if (!r.choices.empty()) {
    std::string s = "one of";
    for (const auto& c : r.choices) s += " \"" + c + "\"";
    return s;
  }
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  if (has_lo && has_hi)
    return fmt::format("in {}{:g}, {:g}{}", r.lo_open ? '(' : '[', r.lo, r.hi, r.hi_open ? ')' : ']');
  if (has_lo) return fmt::format("{} {:g}", r.lo_open ? ">" : ">=", r.lo);
  if (has_hi) return fmt::format("{} {:g}", r.hi_open ? "<" : "<=", r.hi);
  return "";
}

void check_number(const std::string& path, double v, const Rule& r) {
  if (!std::isfinite(v)) throw ConfigError(path, fmt::format("{} is not a finite number", v));
  const bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  if (below || above) throw ConfigError(path, fmt::format("{:g} is not allowed: must be {}", v, rule_text(r)));
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

std::string render(const toml::node& n) {
  std::ostringstream s;
  n.visit([&](const auto& v) { s << v; });
  return s.str();
}

// Reads declared keys from a table, checking type and rule; remembers which keys it knows.
class Reader {
 public:
  Reader(const toml::table& root, std::string display_prefix = "")
      : root_(root), prefix_(std::move(display_prefix)) {
    if (prefix_.empty()) known_.insert(kDerivedTable);  // a record of derived values, not read
  }

  template <class T>
  void value(const std::string& path, T& field, const std::string&, const Rule& rule) {
    known_.insert(path);
    const toml::node* node = root_.at_path(path).node();
    if (!node) return;
    read(prefix_ + path, *node, field, rule);
  }

  template <class T, class F>
  void table_array(const std::string& path, std::vector<T>& field, const std::string&, F visit_element) {
    known_.insert(path);
    const toml::node* node = root_.at_path(path).node();
    if (!node) return;
    const toml::array* arr = node->as_array();
    if (!arr) throw ConfigError(path, fmt::format("expected an array of tables, got {}", type_name(*node)));
    field.clear();
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const std::string where = fmt::format("{}{}[{}]", prefix_, path, k);
      const toml::table* t = (*arr)[k].as_table();
      if (!t) throw ConfigError(where, fmt::format("expected a table, got {}", type_name((*arr)[k])));
      T element{};
      Reader sub(*t, where + ".");
      visit_element(sub, element);
      sub.reject_unknown();
      field.push_back(element);
    }
  }

  // Any key in the table that no visit declared is an error (a typo must not pass silently).
  void reject_unknown() const { walk(root_, ""); }

 private:
  static void read(const std::string& path, const toml::node& n, double& out, const Rule& rule) {
    if (auto v = n.value_exact<double>()) out = *v;
    else if (auto i = n.value_exact<std::int64_t>()) out = static_cast<double>(*i);
    else throw ConfigError(path, fmt::format("expected a number, got {} ({})", type_name(n), render(n)));
    check_number(path, out, rule);
  }
  static void read(const std::string& path, const toml::node& n, std::optional<double>& out, const Rule& rule) {
    double v = 0.0;
    read(path, n, v, rule);
    out = v;
  }
  static void read(const std::string& path, const toml::node& n, std::int64_t& out, const Rule& rule) {
    if (auto i = n.value_exact<std::int64_t>()) out = *i;
    else throw ConfigError(path, fmt::format("expected an integer, got {} ({})", type_name(n), render(n)));
    check_number(path, static_cast<double>(out), rule);
  }
  static void read(const std::string& path, const toml::node& n, bool& out, const Rule&) {
    if (auto b = n.value_exact<bool>()) out = *b;
    else throw ConfigError(path, fmt::format("expected true or false, got {} ({})", type_name(n), render(n)));
  }
  static void read(const std::string& path, const toml::node& n, std::string& out, const Rule& rule) {
    if (auto s = n.value_exact<std::string>()) out = *s;
    else throw ConfigError(path, fmt::format("expected a string, got {} ({})", type_name(n), render(n)));
    if (!rule.choices.empty() && std::find(rule.choices.begin(), rule.choices.end(), out) == rule.choices.end())
      throw ConfigError(path, fmt::format("\"{}\" is not allowed: must be {}", out, rule_text(rule)));
  }
  static void read(const std::string& path, const toml::node& n, std::array<double, 3>& out, const Rule& rule) {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3)
      throw ConfigError(path, fmt::format("expected an array of 3 numbers, got {}", render(n)));
    for (std::size_t k = 0; k < 3; ++k) read(fmt::format("{}[{}]", path, k), (*a)[k], out[k], rule);
  }

  void walk(const toml::table& t, const std::string& base) const {
    for (const auto& [key, node] : t) {
      const std::string path = base.empty() ? std::string(key.str()) : base + "." + std::string(key.str());
      if (known_.count(path)) continue;
      const bool is_section = std::any_of(known_.begin(), known_.end(), [&](const std::string& k) {
        return k.size() > path.size() && k.compare(0, path.size(), path) == 0 && k[path.size()] == '.';
      });
      if (is_section && node.is_table()) {
        walk(*node.as_table(), path);
        continue;
      }
      if (is_section) {
        std::string keys;
        for (const std::string& k : known_)
          if (k.size() > path.size() && k.compare(0, path.size() + 1, path + ".") == 0)
            keys += (keys.empty() ? "" : ", ") + k;
        throw ConfigError(prefix_ + path, fmt::format("is a section, not a value ({}): set one of its keys: {}",
                                                      type_name(node), keys));
      }
      throw ConfigError(prefix_ + path, "unknown key" + suggestion(path));
    }
  }

  std::string suggestion(const std::string& path) const {
    auto distance = [](const std::string& a, const std::string& b) {
      std::vector<std::size_t> row(b.size() + 1);
      for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
      for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
          const std::size_t up = row[j];
          row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
          diag = up;
        }
      }
      return row[b.size()];
    };
    std::string best;
    std::size_t best_d = 4;  // suggest only close matches
    for (const auto& k : known_) {
      const std::size_t d = distance(path, k);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    return best.empty() ? std::string(" (see docs/config.md for the keys)") : " (did you mean " + prefix_ + best + "?)";
  }

  const toml::table& root_;
  std::string prefix_;
  std::set<std::string> known_;
};

toml::table& subtable(toml::table& root, const std::vector<std::string>& parts) {
  toml::table* t = &root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    auto [it, inserted] = t->insert(parts[k], toml::table{});
    (void)inserted;
    t = it->second.as_table();
  }
  return *t;
}

// Writes every declared key (resolved optionals included) into a TOML table; the keys in
// `derived` into the table `derived_table` instead (under the same section names).
class Writer {
 public:
  explicit Writer(const std::set<std::string>& derived) : derived_(derived) {}
  toml::table table;
  toml::table derived_table;

  template <class T>
  void value(const std::string& path, const T& field, const std::string&, const Rule&) {
    const auto parts = split_path(path);
    toml::table& t = subtable(derived_.count(path) ? derived_table : table, parts);
    if constexpr (std::is_same_v<T, std::optional<double>>) {
      if (field) t.insert_or_assign(parts.back(), *field);
    } else if constexpr (std::is_same_v<T, std::array<double, 3>>) {
      t.insert_or_assign(parts.back(), toml::array{field[0], field[1], field[2]});
    } else {
      t.insert_or_assign(parts.back(), field);
    }
  }

  template <class T, class F>
  void table_array(const std::string& path, const std::vector<T>& field, const std::string&, F visit_element) {
    toml::array arr;
    const std::set<std::string> none;
    for (const T& e : field) {
      Writer sub(none);
      visit_element(sub, const_cast<T&>(e));
      arr.push_back(std::move(sub.table));
    }
    table.insert_or_assign(path, std::move(arr));
  }

 private:
  const std::set<std::string>& derived_;
};

// Resets the optional keys named in `derived` to absent.
class DerivedForgetter {
 public:
  explicit DerivedForgetter(const std::set<std::string>& derived) : derived_(derived) {}

  template <class T>
  void value(const std::string& path, T& field, const std::string&, const Rule&) {
    if constexpr (std::is_same_v<T, std::optional<double>>) {
      if (derived_.count(path)) field.reset();
    }
  }
  template <class T, class F>
  void table_array(const std::string&, std::vector<T>&, const std::string&, F) {}

 private:
  const std::set<std::string>& derived_;
};

// Lists every key with its type, default and meaning.
class ReferenceWriter {
 public:
  std::string out;
  std::string prefix;

  template <class T>
  void value(const std::string& path, const T& field, const std::string& doc, const Rule& rule) {
    out += fmt::format("| `{}{}` | {} | {} | {} | {} |\n", prefix, path, type_of(field), default_of(field), doc,
                       rule_text(rule));
  }

  template <class T, class F>
  void table_array(const std::string& path, const std::vector<T>& field, const std::string& doc, F visit_element) {
    out += fmt::format("| `{}` | array of tables | {} entries | {} | |\n", path, field.size(), doc);
    ReferenceWriter sub;
    sub.prefix = path + "[].";
    T element = field.empty() ? T{} : field.front();
    visit_element(sub, element);
    out += sub.out;
  }

 private:
  static std::string type_of(bool) { return "boolean"; }
  static std::string type_of(double) { return "number"; }
  static std::string type_of(const std::optional<double>&) { return "number (optional)"; }
  static std::string type_of(std::int64_t) { return "integer"; }
  static std::string type_of(const std::string&) { return "string"; }
  static std::string type_of(const std::array<double, 3>&) { return "3 numbers"; }
  static std::string default_of(bool v) { return v ? "true" : "false"; }
  static std::string default_of(double v) { return fmt::format("{:g}", v); }
  static std::string default_of(const std::optional<double>& v) { return v ? fmt::format("{:g}", *v) : "derived"; }
  static std::string default_of(std::int64_t v) { return fmt::format("{}", v); }
  static std::string default_of(const std::string& v) { return v.empty() ? "\"\"" : "\"" + v + "\""; }
  static std::string default_of(const std::array<double, 3>& v) { return fmt::format("[{:g}, {:g}, {:g}]", v[0], v[1], v[2]); }
};

}  // namespace

Config config_from_toml(const toml::table& table) {
  Config c;
  Reader reader(table);
  visit_config(reader, c);
  reader.reject_unknown();
  if (const toml::node* derived = table.get(kDerivedTable); derived && !derived->is_table()) {
    throw ConfigError(kDerivedTable, fmt::format("expected a table (granseg writes the values it derived there), got {}",
                                                 type_name(*derived)));
  }
  // The single cell has no divider window and one piston, driven by drive.*: a window.* or
  // pistons.* value given for it would be silently ignored, so it is refused. Not in a resolved
  // config granseg wrote (it has a [derived] table): design's flux scans of older builds wrote
  // their double base's window there, and such runs must stay readable.
  if (c.cell.kind == "single" && !table.contains(kDerivedTable)) {
    const Config defaults;
    const auto refuse = [](const std::string& key) {
      throw ConfigError(key, "a double-cell key (cell.kind = \"double\"), which the single cell would ignore: it has no divider window "
                             "(its windows are [[virtual_windows]]) and one piston, driven by drive.*; remove it");
    };
    if (c.window.center != defaults.window.center) refuse("window.center");
    if (c.window.width != defaults.window.width) refuse("window.width");
    if (c.window.bottom != defaults.window.bottom) refuse("window.bottom");
    if (c.window.height) refuse("window.height");
    for (auto [name, piston] : {std::pair{"left_1", &c.pistons.left_1}, std::pair{"left_2", &c.pistons.left_2},
                                std::pair{"right_1", &c.pistons.right_1}, std::pair{"right_2", &c.pistons.right_2}}) {
      const std::string key = std::string("pistons.") + name;
      if (piston->amplitude) refuse(key + ".amplitude");
      if (piston->frequency) refuse(key + ".frequency");
      if (piston->phase) refuse(key + ".phase");
    }
  }
  // The double cell counts crossings of its divider window, not collisions with virtual
  // windows: windows given for it would be silently ignored, so they are refused.
  if (c.cell.kind == "double") {
    if (const toml::array* windows = table["virtual_windows"].as_array(); windows && !windows->empty()) {
      throw ConfigError("virtual_windows",
                        "the double cell (cell.kind = \"double\") has no virtual windows: it measures the crossings "
                        "of its divider window (window.*); remove [[virtual_windows]], or use cell.kind = \"single\"");
    }
  }
  return c;
}

Config load_config_string(std::string_view text, const std::vector<std::string>& overrides) {
  toml::table table;
  try {
    table = toml::parse(text);
  } catch (const toml::parse_error& e) {
    throw ConfigError("", fmt::format("TOML syntax error at line {}, column {}: {}", e.source().begin.line,
                                      e.source().begin.column, e.description()));
  }
  for (const auto& o : overrides) apply_override(table, o);
  Config c = config_from_toml(table);
  // A relative path is read from the working directory; the resolved config (config.toml of
  // the run) holds it absolute, so that rerunning that file works from anywhere.
  if (!c.particles.initial_state.empty())
    c.particles.initial_state = std::filesystem::absolute(c.particles.initial_state).lexically_normal().string();
  return c;
}

Config load_config(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file);
  if (!in) throw ConfigError("", fmt::format("cannot read config file '{}'", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    Config c = load_config_string(ss.str(), overrides);
    // An empty file is a valid config (every default), but more often a mistake: say so.
    if (toml::parse(ss.str()).empty()) {
      fmt::print(stderr, "granseg: {} sets no keys: every key {}takes its default (docs/config.md)\n", file.string(),
                 overrides.empty() ? "" : "not given with --set ");
    }
    return c;
  } catch (const ConfigError& e) {
    // Say where the value came from: a --set of that key, or the file.
    const bool from_set = !e.key().empty() && std::any_of(overrides.begin(), overrides.end(), [&](const std::string& o) {
      return override_key(o) == e.key();
    });
    throw ConfigError(e.key(), fmt::format("{} ({})", e.message(),
                                           from_set ? "from the override of " + e.key() + " (--set, or a sweep's point)"
                                                    : "in " + file.string()));
  }
}

std::string config_to_string(const Config& config) {
  Writer w(config.derived);
  Config copy = config;
  visit_config(w, copy);
  std::ostringstream s;
  s << "# Resolved configuration written by granseg " << build_version() << ": every key, defaults written out.\n"
    << "# SI units. Rerunning this file with the same build reproduces the run bitwise.\n\n"
    << w.table << "\n";
  if (!w.derived_table.empty()) {
    s << "\n# [derived]: values granseg computed from the keys above (run.dt from run.dt_fraction and the contact\n"
      << "# duration, gamma_t = gamma_n / 2, ...), written for the record. Reading this file ignores them and\n"
      << "# derives them again, so a changed key (--set contact.particle.restitution=0.6) changes them too.\n"
      << "# To fix one of them, set it in its own section above.\n"
      << toml::table{{kDerivedTable, std::move(w.derived_table)}} << "\n";
  }
  return s.str();
}

void forget_derived_values(Config& config) {
  DerivedForgetter f(config.derived);
  visit_config(f, config);
  config.derived.clear();
}

std::string config_reference_markdown() {
  ReferenceWriter w;
  Config defaults;
  visit_config(w, defaults);
  return "| key | type | default | meaning | allowed |\n|---|---|---|---|---|\n" + w.out;
}

}  // namespace granseg
