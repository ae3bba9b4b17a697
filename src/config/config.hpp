#pragma once
// The run configuration: plain data, no physics. Every key is declared once, in
// visit_config() (config_schema.hpp); reading, writing the resolved config and the key
// reference in docs/config.md all walk that one declaration.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace granseg {

// A configuration problem: names the key, the value and what is allowed.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, std::string message)
      : std::runtime_error(key.empty() ? message : key + ": " + message),
        key_(std::move(key)),
        message_(std::move(message)) {}
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string key_, message_;
};

struct ContactMaterialConfig {
  double stiffness = 1.0e4;
  double restitution = 0.8;
  double friction = 0.3;
  std::optional<double> tangential_damping;  // resolved to gamma_n / 2 when absent
};

struct VirtualWindowConfig {
  std::string name;
  double center = 0.0;  // x of the window centre [m]
  double width = 0.012; // extent in x [m]
  double bottom = 0.0;  // z of its lower edge [m]
  std::optional<double> height;  // extent in z [m]; absent: up to the top (the full height by default)

  // z of the upper edge in a cell of height cell_height.
  double top(double cell_height) const { return height ? bottom + *height : cell_height; }
};

// One piston of the double cell; absent values are resolved from drive.* (right pistons) or
// to a static wall (left pistons).
struct PistonConfig {
  std::optional<double> amplitude, frequency, phase;
};

struct Config {
  struct Run {
    double duration = 60.0;  // with until_steady: derived, = max_duration (the most the run may last)
    // Adaptive length (double cell): stop once the segregation analysis shows the plateau,
    // between min_duration and max_duration (src/run/until_steady.hpp).
    bool until_steady = false;
    std::optional<double> min_duration, max_duration;
    std::int64_t seed = 1;
    double dt_fraction = 0.1;
    std::optional<double> dt;  // takes precedence over dt_fraction when given
    double output_interval = 0.01;
    double progress_interval = 2.0;
    double snapshot_interval = 0.0;  // 0: no VTK snapshots
    std::int64_t threads = 1;
    double checkpoint_interval = 10.0;
    double max_overlap_fraction = 0.2;
  } run;
  struct Particles {
    std::int64_t count = 2000;
    double radius = 0.5e-3;
    double density = 4500.0;
    double initial_speed = 0.1;
    std::string initial_state;  // CSV path; empty: random placement
  } particles;
  struct Contact {
    ContactMaterialConfig particle;
    ContactMaterialConfig wall;
    std::string lever_arm = "radius";  // "radius" (paper Eq. 2) or "contact_point"
  } contact;
  struct Cell {
    std::string kind = "single";
    double length = 0.080;
    double width = 0.025;
    double height = 0.025;
    double divider_thickness = 0.0;  // double cell: the plate between the compartments [m]
  } cell;
  struct Window {  // double cell: the opening in the divider
    double center = 0.020;  // x_l, from the left piston's mean position [m]
    double width = 0.012;
    double bottom = 0.0;
    std::optional<double> height;  // resolved to the full cell height
  } window;
  struct Pistons {
    PistonConfig left_1, left_2, right_1, right_2;
  } pistons;
  struct Drive {
    double amplitude = 3.0e-3;
    double frequency = 10.0;
    double phase = 0.0;
  } drive;
  struct Gravity {
    std::array<double, 3> vector = {0.0, 0.0, 0.0};
  } gravity;
  struct Neighbor {
    double skin = 0.2e-3;
  } neighbor;
  struct Measure {
    std::optional<double> steady_start;  // resolved to duration / 2 when absent
    double sample_interval = 1.0e-3;
    std::int64_t blocks = 10;
    std::int64_t profile_slabs = 20;
    std::int64_t containment_check_steps = 100;
  } measure;
  std::vector<VirtualWindowConfig> virtual_windows = {
      {"near_cool_end", 0.010, 0.012, 0.0, std::nullopt}, {"middle", 0.025, 0.012, 0.0, std::nullopt},
      {"far", 0.040, 0.012, 0.0, std::nullopt}};

  // The keys resolve_config() computed rather than read (run.dt from run.dt_fraction, gamma_t
  // from gamma_n, ...). config.toml writes them under [derived], for the record only: reading
  // the file derives them again, so that a rerun with a changed key (a new restitution) does
  // not keep values computed from the old one. Not a config key itself.
  std::set<std::string> derived;
};

// Parse TOML text (with `--set key=value` overrides applied on top) into a Config.
// Throws ConfigError for syntax errors, wrong types, values out of range and unknown keys.
Config config_from_toml(const toml::table& table);
Config load_config(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
Config load_config_string(std::string_view text, const std::vector<std::string>& overrides = {});

// Apply one `section.key=value` override to a parsed table. The value is read as a TOML
// value (number, string, array, inline table); anything that does not parse is a string.
void apply_override(toml::table& table, const std::string& assignment);
// The key of a --set assignment, without the spaces around it ('run.duration ' -> run.duration).
std::string override_key(const std::string& assignment);
// Sets the value at a dotted path (creating the tables on the way); a path through a
// non-table throws ConfigError, its message prefixed by context.
void set_at_path(toml::table& table, const std::string& path, toml::node&& value, const std::string& context = "");

// A TOML file (a sweep, design or cost-model file) as a table; a syntax error or an unreadable
// file throws ConfigError under `key`, naming the file, line and column.
toml::table read_toml_file(const std::filesystem::path& file, const std::string& key = "");

// A TOML value as the text `--set key=value` takes (the sweep and design files' values): the
// shortest text of a float that reads back to the same double, kept a float (10 -> 10.0).
std::string toml_value_text(const toml::node& node);

// The config as TOML text, every key written out: the keys in config.derived under a
// [derived] table of their own (which config_from_toml reads past), the others in their
// sections.
std::string config_to_string(const Config& config);

// Forget every derived value (each optional key in config.derived is reset to absent), so
// that resolve_config() computes it again from the keys it depends on.
void forget_derived_values(Config& config);

// Markdown table of every key: name, type, default, meaning.
std::string config_reference_markdown();

}  // namespace granseg
