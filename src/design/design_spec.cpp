#include "design/design_spec.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "config/config.hpp"
#include "core/constants.hpp"

namespace granseg {
namespace {

void only_keys(const toml::table& t, const std::string& where, const std::set<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(where.empty() ? key : where + "." + key, "unknown key (expected " + list + ")");
    }
  }
}

const toml::table* table_at(const toml::table& t, const std::string& key) {
  const toml::node* n = t.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) throw ConfigError(key, "expected a table [" + key + "]");
  return n->as_table();
}

std::optional<double> number_at(const toml::table& t, const std::string& key, const std::string& where) {
  const toml::node* n = t.get(key);
  if (!n) return std::nullopt;
  if (!n->is_number()) throw ConfigError(where, "expected a number");
  return n->value<double>();
}

double positive(const toml::table& t, const std::string& key, const std::string& where, std::optional<double> fallback) {
  const auto v = number_at(t, key, where);
  if (!v && !fallback) throw ConfigError(where, "missing: the design needs it");
  const double x = v.value_or(fallback.value_or(0.0));
  if (!(x > 0.0) || !std::isfinite(x)) throw ConfigError(where, fmt::format("{} must be a positive number", x));
  return x;
}

// A list of numbers, or { first, last, step } (last included when the steps reach it).
std::vector<double> number_axis(const toml::node& node, const std::string& where) {
  std::vector<double> out;
  if (const toml::array* a = node.as_array()) {
    for (const auto& v : *a) {
      if (!v.is_number()) throw ConfigError(where, "expected a list of numbers");
      out.push_back(*v.value<double>());
    }
  } else if (const toml::table* r = node.as_table()) {
    only_keys(*r, where, {"first", "last", "step"});
    const auto first = number_at(*r, "first", where + ".first"), last = number_at(*r, "last", where + ".last"),
               step = number_at(*r, "step", where + ".step");
    if (!first || !last || !step) throw ConfigError(where, "a range needs first, last and step");
    if (!(*step > 0.0) || !(*last >= *first)) throw ConfigError(where, "a range needs step > 0 and last >= first");
    if ((*last - *first) / *step > 10000) throw ConfigError(where, "more than 10000 values");
    for (double x = *first; x <= *last * (1.0 + 1e-12) + 1e-15; x = *first + *step * static_cast<double>(out.size()))
      out.push_back(x);
  } else {
    throw ConfigError(where, "expected a list of values or a range { first, last, step }");
  }
  if (out.empty()) throw ConfigError(where, "no values: the design has no candidates");
  std::vector<double> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) throw ConfigError(where, "a value appears twice");
  return out;
}

std::vector<std::int64_t> count_axis(const toml::node& node, const std::string& where) {
  std::vector<std::int64_t> out;
  for (const double x : number_axis(node, where)) {
    if (x < 1.0 || std::floor(x) != x || x > 1e8) throw ConfigError(where, fmt::format("{} is not a particle count", x));
    out.push_back(static_cast<std::int64_t>(x));
  }
  return out;
}

std::vector<std::int64_t> seeds_of(const toml::node& node, const std::string& where) {
  std::vector<std::int64_t> out;
  if (node.is_integer()) {
    const auto n = *node.value<std::int64_t>();
    if (n < 1 || n > 1000) throw ConfigError(where, fmt::format("{} is not between 1 and 1000", n));
    for (std::int64_t s = 1; s <= n; ++s) out.push_back(s);
  } else if (const toml::array* a = node.as_array()) {
    for (const auto& v : *a) {
      if (!v.is_integer() || *v.value<std::int64_t>() < 0) throw ConfigError(where, "seeds must be whole numbers >= 0");
      const auto s = *v.value<std::int64_t>();
      if (std::find(out.begin(), out.end(), s) != out.end()) throw ConfigError(where, fmt::format("seed {} twice", s));
      out.push_back(s);
    }
    if (out.empty()) throw ConfigError(where, "the list of seeds is empty");
  } else {
    throw ConfigError(where, "expected a count (seeds = 2) or a list (seeds = [1, 2])");
  }
  return out;
}

}  // namespace

const char* to_string(DesignObjective o) { return o == DesignObjective::eps_at_time ? "eps_at_T" : "time_to_eps"; }

std::string drive_label(const DesignDrive& d, bool gravity) {
  return fmt::format("f{:g}Hz_A{:g}mm_g{}", d.frequency, d.amplitude * 1e3, gravity ? 1 : 0);
}

std::string window_name(double center) { return fmt::format("x{:g}mm", std::round(center * 1e7) / 1e4); }

DesignSpec read_design(const std::filesystem::path& file) {
  toml::table t = read_toml_file(file);
  only_keys(t, "", {"base", "set", "candidates", "limits", "objective", "flux", "confirm", "model"});
  DesignSpec spec;
  spec.file = file;
  const auto base = t["base"].value<std::string>();
  if (!base) throw ConfigError("base", "the design needs base = \"a double-cell scenario.toml\"");
  spec.base = (std::filesystem::path(*base).is_absolute() ? std::filesystem::path(*base) : file.parent_path() / *base)
                  .lexically_normal();
  if (!std::filesystem::exists(spec.base)) throw ConfigError("base", spec.base.string() + " does not exist");
  if (const toml::table* set = table_at(t, "set")) {
    for (const auto& [k, v] : *set) {
      const std::string key(k.str());
      if (key == "particles.count" || key == "window.center" || key == "drive.frequency" || key == "drive.amplitude" ||
          key == "gravity.vector" || key == "run.seed" || key == "cell.kind") {
        throw ConfigError("set." + key, "is set by the design itself (candidates, seeds, scans): not in [set]");
      }
      spec.fixed.push_back(key + "=" + toml_value_text(v));
    }
  }

  const toml::table* cand = table_at(t, "candidates");
  if (!cand) throw ConfigError("candidates", "the design needs a [candidates] table");
  only_keys(*cand, "candidates", {"particles.count", "window.center", "drive.frequency", "drives", "gravity"});
  const Config base_config = load_config(spec.base, spec.fixed);
  if (base_config.cell.kind != "double") {
    throw ConfigError("base", fmt::format("{} has cell.kind = \"{}\": a design is of the two-compartment cell "
                                          "(cell.kind = \"double\")",
                                          spec.base.string(), base_config.cell.kind));
  }
  spec.counts = cand->get("particles.count") ? count_axis(*cand->get("particles.count"), "candidates.particles.count")
                                             : std::vector<std::int64_t>{base_config.particles.count};
  spec.window_centers = cand->get("window.center") ? number_axis(*cand->get("window.center"), "candidates.window.center")
                                                   : std::vector<double>{base_config.window.center};
  if (cand->get("drive.frequency") && cand->get("drives")) {
    throw ConfigError("candidates.drives", "give drive.frequency (at the base's amplitude) or drives, not both");
  }
  if (const toml::node* f = cand->get("drive.frequency")) {
    for (const double x : number_axis(*f, "candidates.drive.frequency")) {
      if (!(x > 0.0)) throw ConfigError("candidates.drive.frequency", fmt::format("{} Hz is not positive", x));
      spec.drives.push_back({x, base_config.drive.amplitude});
    }
  } else if (const toml::node* d = cand->get("drives")) {
    const toml::array* a = d->as_array();
    if (!a || a->empty()) throw ConfigError("candidates.drives", "expected a non-empty list of { frequency, amplitude }");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string where = fmt::format("candidates.drives[{}]", i);
      const toml::table* p = (*a)[i].as_table();
      if (!p) throw ConfigError(where, "expected { frequency = ..., amplitude = ... }");
      only_keys(*p, where, {"frequency", "amplitude"});
      spec.drives.push_back({positive(*p, "frequency", where + ".frequency", std::nullopt),
                             positive(*p, "amplitude", where + ".amplitude", std::nullopt)});
    }
  } else {
    spec.drives.push_back({base_config.drive.frequency, base_config.drive.amplitude});
  }
  for (std::size_t i = 0; i < spec.drives.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (spec.drives[i].frequency == spec.drives[j].frequency && spec.drives[i].amplitude == spec.drives[j].amplitude)
        throw ConfigError("candidates.drives", fmt::format("the drive {} Hz, {} m appears twice",
                                                           spec.drives[i].frequency, spec.drives[i].amplitude));
  const bool base_has_gravity = base_config.gravity.vector != std::array<double, 3>{0.0, 0.0, 0.0};
  if (const toml::node* g = cand->get("gravity")) {
    const toml::array* a = g->as_array();
    if (!a || a->empty()) throw ConfigError("candidates.gravity", "expected a list: [\"off\"], [\"on\"] or both");
    for (const auto& v : *a) {
      const auto s = v.value<std::string>();
      if (!s || (*s != "on" && *s != "off")) throw ConfigError("candidates.gravity", "each entry is \"on\" or \"off\"");
      if (*s == "on" && !base_has_gravity) {
        throw ConfigError("candidates.gravity", "\"on\" means the base's gravity.vector, which is zero: set it in "
                                                "the base scenario");
      }
      if (std::find(spec.gravity.begin(), spec.gravity.end(), *s == "on") != spec.gravity.end())
        throw ConfigError("candidates.gravity", "\"" + *s + "\" appears twice");
      spec.gravity.push_back(*s == "on");
    }
  } else {
    spec.gravity.push_back(base_has_gravity);
  }

  const toml::table* lim = table_at(t, "limits");
  if (!lim) throw ConfigError("limits", "the design needs [limits] with max_gamma and max_time");
  only_keys(*lim, "limits", {"max_gamma", "max_time", "min_eps"});
  spec.limits.max_gamma = positive(*lim, "max_gamma", "limits.max_gamma", std::nullopt);
  spec.limits.time_limit = positive(*lim, "max_time", "limits.max_time", std::nullopt);
  if (const auto e = number_at(*lim, "min_eps", "limits.min_eps")) {
    if (!(*e > 0.0 && *e < 0.5)) throw ConfigError("limits.min_eps", fmt::format("{} must lie in (0, 0.5)", *e));
    spec.limits.min_eps = *e;
  }
  // The tau rule averages |eps_1| over 5 s and eps(T) over the last 5 s: T must hold several.
  if (spec.limits.time_limit < 20.0) {
    throw ConfigError("limits.max_time", fmt::format("{} s is shorter than 20 s: eps(T) and tau average over 5 s "
                                                     "windows, and the DEM needs several",
                                                     spec.limits.time_limit));
  }

  if (const toml::table* obj = table_at(t, "objective")) {
    only_keys(*obj, "objective", {"kind", "eps"});
    const std::string kind = (*obj)["kind"].value<std::string>().value_or("eps_at_T");
    if (kind == "eps_at_T") {
      spec.objective = DesignObjective::eps_at_time;
    } else if (kind == "time_to_eps") {
      spec.objective = DesignObjective::time_to_eps;
    } else {
      throw ConfigError("objective.kind", "\"" + kind + "\": expected \"eps_at_T\" or \"time_to_eps\"");
    }
    if (const auto e = number_at(*obj, "eps", "objective.eps")) {
      if (!(*e > 0.0 && *e < 0.5)) throw ConfigError("objective.eps", fmt::format("{} must lie in (0, 0.5)", *e));
      spec.target_eps = *e;
    }
  }
  if (spec.objective == DesignObjective::time_to_eps && !spec.target_eps) {
    throw ConfigError("objective.eps", "the time_to_eps objective needs the eps to reach");
  }
  if (spec.objective == DesignObjective::eps_at_time && spec.target_eps) {
    throw ConfigError("objective.eps", "applies to kind = \"time_to_eps\" only (for eps_at_T use limits.min_eps)");
  }

  const std::int64_t n_max = *std::max_element(spec.counts.begin(), spec.counts.end());
  if (const toml::table* flux = table_at(t, "flux")) {
    only_keys(*flux, "flux", {"counts", "duration", "seeds"});
    if (const toml::node* c = flux->get("counts")) spec.flux_counts = count_axis(*c, "flux.counts");
    spec.flux_duration = positive(*flux, "duration", "flux.duration", spec.flux_duration);
    if (const toml::node* s = flux->get("seeds")) spec.flux_seeds = seeds_of(*s, "flux.seeds");
  }
  if (spec.flux_counts.empty()) {
    const int k = 16;
    for (int i = 1; i <= k; ++i) spec.flux_counts.push_back(std::max<std::int64_t>(1, (n_max * i + k / 2) / k));
    spec.flux_counts.erase(std::unique(spec.flux_counts.begin(), spec.flux_counts.end()), spec.flux_counts.end());
  }
  std::sort(spec.flux_counts.begin(), spec.flux_counts.end());
  if (spec.flux_counts.size() < 3) throw ConfigError("flux.counts", "F(N) needs at least 3 particle counts");
  if (spec.flux_counts.back() < n_max) {
    throw ConfigError("flux.counts", fmt::format("the largest count, {}, is below the largest candidate N = {}: the "
                                                 "model needs F up to N (N_1 can reach N)",
                                                 spec.flux_counts.back(), n_max));
  }

  if (const toml::table* conf = table_at(t, "confirm")) {
    only_keys(*conf, "confirm", {"count", "seeds", "base"});
    if (const toml::node* n = conf->get("base")) {
      if (!n->is_boolean()) throw ConfigError("confirm.base", "expected true or false");
      spec.confirm_base = *n->value<bool>();
    }
    for (const auto& [key, target] : {std::pair<std::string, std::size_t*>{"count", &spec.confirm_count},
                                      std::pair<std::string, std::size_t*>{"seeds", &spec.confirm_seeds}}) {
      if (const toml::node* n = conf->get(key)) {
        if (!n->is_integer() || *n->value<std::int64_t>() < 0 || *n->value<std::int64_t>() > 1000)
          throw ConfigError("confirm." + key, "expected a whole number in [0, 1000]");
        *target = static_cast<std::size_t>(*n->value<std::int64_t>());
      }
    }
    if ((spec.confirm_count > 0 || spec.confirm_base) && spec.confirm_seeds == 0)
      throw ConfigError("confirm.seeds", "at least 1 for a confirmation (count = 0 confirms nothing)");
  }
  if (const toml::table* model = table_at(t, "model")) {
    only_keys(*model, "model", {"bootstrap", "smooth", "start"});
    if (const toml::node* st = model->get("start")) {
      const auto v = st->value<std::string>();
      if (!v || (*v != "seed" && *v != "fluctuation"))
        throw ConfigError("model.start", "expected \"seed\" (N/2 + 1) or \"fluctuation\" (N/2 + sqrt(N)/2)");
      spec.start_at_fluctuation = *v == "fluctuation";
    }
    if (const toml::node* b = model->get("bootstrap")) {
      if (!b->is_integer() || *b->value<std::int64_t>() < 0 || *b->value<std::int64_t>() > 100000)
        throw ConfigError("model.bootstrap", "expected a whole number in [0, 100000]");
      spec.bootstrap = static_cast<std::size_t>(*b->value<std::int64_t>());
    }
    if (const auto s = (*model)["smooth"].value<std::string>()) {
      try {
        spec.smoothing = flux_smoothing_from(*s);
      } catch (const std::exception& e) {
        throw ConfigError("model.smooth", e.what());
      }
    }
  }
  return spec;
}

}  // namespace granseg
