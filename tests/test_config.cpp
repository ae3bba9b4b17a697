// Config loading: every bad input is an error naming the key; the resolved config round-trips;
// overrides work; docs/config.md matches the schema.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/config.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"

using namespace granseg;

namespace {
// Load, resolve and build (every check, file reading included), returning the error's key, or "" if none.
std::string error_key(const std::string& toml, const std::vector<std::string>& overrides = {},
                      std::string* message = nullptr) {
  try {
    build_scenario(load_config_string(toml, overrides));
  } catch (const ConfigError& e) {
    if (message) *message = e.what();
    return e.key();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultsAreValid) { EXPECT_EQ(error_key(""), ""); }

struct BadInput {
  std::string override_text;
  std::string key;
  std::string mentions;  // the message must contain this (the value or the limit)
  friend void PrintTo(const BadInput& b, std::ostream* os) { *os << "--set " << b.override_text; }
};

class ConfigErrors : public ::testing::TestWithParam<BadInput> {};

TEST_P(ConfigErrors, NamesTheKeyAndTheValue) {
  const auto& p = GetParam();
  std::string msg;
  EXPECT_EQ(error_key("", {p.override_text}, &msg), p.key) << msg;
  EXPECT_NE(msg.find(p.mentions), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    All, ConfigErrors,
    ::testing::Values(BadInput{"particles.radius=-0.001", "particles.radius", "-0.001"},
                      BadInput{"contact.particle.restitution=1.5", "contact.particle.restitution", "(0, 1]"},
                      BadInput{"contact.wall.restitution=0", "contact.wall.restitution", "(0, 1]"},
                      BadInput{"contact.wall.friction=-0.1", "contact.wall.friction", ">= 0"},
                      BadInput{"run.dt_fraction=0.3", "run.dt_fraction", "0.3"},
                      BadInput{"run.dt=1e-5", "run.dt", "t_c/5"},
                      BadInput{"particles.count=200000", "particles.count", "more particles than fit"},
                      BadInput{"particles.count=2.5", "particles.count", "integer"},
                      BadInput{"virtual_windows=[{name=\"w\",center=0.079,width=0.012}]", "virtual_windows[0].center",
                               "outside its wall"},
                      BadInput{"virtual_windows=[{name=\"w\",cnter=0.01}]", "virtual_windows[0].cnter", "unknown key"},
                      BadInput{"run.durtion=5", "run.durtion", "did you mean run.duration"},
                      BadInput{"run.duration=\"long\"", "run.duration", "expected a number"},
                      BadInput{"run.duration=nan", "run.duration", "finite"},
                      BadInput{"gravity.vector=[0,9.81]", "gravity.vector", "3 numbers"},
                      BadInput{"cell.kind=triple", "cell.kind", "triple"},
                      BadInput{"drive.amplitude=0.0796", "drive.amplitude", "0.0796"},
                      BadInput{"measure.steady_start=100", "measure.steady_start", "100"},
                      BadInput{"particles.initial_state=/nonexistent/file.csv", "particles.initial_state",
                               "/nonexistent/file.csv"},
                      BadInput{"run.checkpoint_interval=1e-9", "run.checkpoint_interval", "shorter than the time step"},
                      BadInput{"contact.particle=1", "contact.particle",
                               "is a section, not a value (an integer): set one of its keys: contact.particle.friction"},
                      // double-cell keys in the (default) single cell, which would ignore them
                      BadInput{"window.center=0.03", "window.center", "the single cell would ignore"},
                      BadInput{"window.height=0.01", "window.height", "the single cell would ignore"},
                      BadInput{"pistons.left_1.frequency=30", "pistons.left_1.frequency",
                               "the single cell would ignore"}),
    [](const ::testing::TestParamInfo<BadInput>& p) {
      std::string name = std::to_string(p.index) + "_";
      for (char ch : p.param.key) name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return name;
    });

TEST(Config, SyntaxErrorGivesLine) {
  try {
    load_config_string("[run]\nduration = = 3\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

TEST(Config, ResolvedConfigRoundTripsExactly) {
  const Config a = resolve_config(load_config_string("[run]\nduration = 1.5\n[particles]\ncount = 123\n",
                                                     {"drive.frequency=7", "gravity.vector=[9.81, 0, 0]"}));
  const std::string text = config_to_string(a);
  const Config b = resolve_config(load_config_string(text));
  EXPECT_EQ(config_to_string(b), text);
  EXPECT_EQ(*b.run.dt, *a.run.dt);  // bit for bit: a rerun takes the same step
  EXPECT_EQ(*b.contact.wall.tangential_damping, *a.contact.wall.tangential_damping);
  EXPECT_EQ(b.particles.count, 123);
  EXPECT_EQ(b.drive.frequency, 7.0);
  EXPECT_EQ(b.gravity.vector[0], 9.81);
  // Every default is written out.
  for (const char* key : {"stiffness", "tangential_damping", "dt_fraction", "steady_start", "profile_slabs"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

TEST(Config, OverrideCreatesAndReplacesKeys) {
  const Config c = load_config_string("[drive]\nfrequency = 10\n", {"drive.frequency=20", "cell.kind=single"});
  EXPECT_EQ(c.drive.frequency, 20.0);
  EXPECT_THROW(load_config_string("", {"noequals"}), ConfigError);
}

TEST(Config, OverrideAllowsSpacesAroundKeyAndValue) {
  const Config c = load_config_string("", {" run.duration = 5 ", "cell.kind =single"});
  EXPECT_EQ(c.run.duration, 5.0);
  EXPECT_EQ(c.cell.kind, "single");
  EXPECT_THROW(load_config_string("", {" = 5"}), ConfigError);
}

TEST(Config, AnErrorSaysWhetherTheValueCameFromSetOrTheFile) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "granseg_config_source.toml";
  std::ofstream(file) << "[particles]\ncount = -3\n";
  const auto message = [&](const std::vector<std::string>& overrides) {
    try {
      load_config(file, overrides);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({}).find("(in " + file.string() + ")"), std::string::npos) << message({});
  const std::string from_set = message({"particles.count=10", "run.duration = -1"});
  EXPECT_NE(from_set.find("run.duration"), std::string::npos) << from_set;
  EXPECT_NE(from_set.find("(from the override of run.duration (--set, or a sweep's point))"), std::string::npos)
      << from_set;
  std::filesystem::remove(file);
}

TEST(Config, ARelativeInitialStateIsResolvedAgainstTheWorkingDirectory) {
  const Config c = load_config_string("", {"particles.initial_state=some/dir/../state.csv"});
  EXPECT_EQ(c.particles.initial_state, (std::filesystem::current_path() / "some/state.csv").string());
  EXPECT_TRUE(load_config_string("").particles.initial_state.empty());
}

TEST(Config, ADoubleCellWindowAboveTheFloorReachesTheTopByDefaultAndErrorsBlameTheKeyGiven) {
  const Config c = resolve_config(load_config_string("", {"cell.kind=double", "window.bottom=0.02"}));
  ASSERT_TRUE(c.window.height.has_value());
  EXPECT_DOUBLE_EQ(*c.window.height, c.cell.height - 0.02);
  EXPECT_EQ(error_key("", {"cell.kind=double", "window.bottom=0.03"}), "window.bottom");
  // A stroke that leaves no room is the piston's fault, not the window's.
  EXPECT_EQ(error_key("", {"cell.kind=double", "pistons.right_1.amplitude=0.081"}), "pistons.right_1.amplitude");
}

TEST(Config, DocsListEveryKeyAsTheCodeDoes) {
  std::ifstream in(std::string(GRANSEG_TEST_SOURCE_DIR) + "/docs/config.md");
  ASSERT_TRUE(in) << "docs/config.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(config_reference_markdown()), std::string::npos)
      << "docs/config.md is out of date: regenerate its table with `build/granseg config-reference`";
}

// Issue 13, item 7: a resolved config.toml must not freeze the values granseg derived.
TEST(Config, DerivedValuesAreMarkedAndDerivedAgainWhenAResolvedConfigIsRerun) {
  const Config first = resolve_config(load_config_string(""));
  const std::string text = config_to_string(first);
  EXPECT_NE(text.find("[derived.contact.particle]"), std::string::npos) << text;
  EXPECT_NE(text.find("[derived.run]"), std::string::npos) << text;
  // gamma_t is no longer written as if the user had set it.
  const toml::table written = toml::parse(text);
  EXPECT_FALSE(written.at_path("contact.particle.tangential_damping").node());
  EXPECT_TRUE(written.at_path("derived.contact.particle.tangential_damping").node());

  const std::vector<std::string> restitution{"contact.particle.restitution=0.6"};
  const Config rerun = resolve_config(load_config_string(text, restitution));
  const Config fresh = resolve_config(load_config_string("", restitution));
  EXPECT_EQ(*rerun.contact.particle.tangential_damping, *fresh.contact.particle.tangential_damping);
  EXPECT_NE(*rerun.contact.particle.tangential_damping, *first.contact.particle.tangential_damping);
  EXPECT_EQ(config_to_string(rerun), config_to_string(fresh));

  // The same for the time step (a new stiffness) and the steady interval (a new duration).
  const Config stiffer = resolve_config(load_config_string(text, {"contact.particle.stiffness=4e4", "run.duration=8"}));
  EXPECT_EQ(*stiffer.run.dt, *resolve_config(load_config_string("", {"contact.particle.stiffness=4e4"})).run.dt);
  EXPECT_EQ(*stiffer.measure.steady_start, 4.0);

  // A value the user set stays set, through any number of reruns.
  const Config set = resolve_config(load_config_string("[contact.particle]\ntangential_damping = 0.001\n"));
  const Config set_rerun = resolve_config(load_config_string(config_to_string(set), restitution));
  EXPECT_EQ(*set_rerun.contact.particle.tangential_damping, 0.001);
  EXPECT_EQ(set_rerun.derived.count("contact.particle.tangential_damping"), 0u);
}

TEST(Config, DoubleCellPistonsFollowTheDriveOfARerun) {
  const Config first = resolve_config(load_config_string("[cell]\nkind = \"double\"\n"));
  const Config rerun = resolve_config(load_config_string(config_to_string(first), {"drive.frequency=20"}));
  EXPECT_EQ(*rerun.pistons.right_1.frequency, 20.0);
  EXPECT_EQ(*rerun.pistons.left_2.frequency, 0.0);
  EXPECT_TRUE(rerun.virtual_windows.empty());
}

TEST(Config, VirtualWindowsGivenForADoubleCellAreRefusedNamingTheKey) {
  std::string message;
  EXPECT_EQ(error_key("[[virtual_windows]]\nname = \"w\"\ncenter = 0.01\nwidth = 0.012\n", {"cell.kind=double"}, &message),
            "virtual_windows");
  EXPECT_NE(message.find("double cell"), std::string::npos) << message;
  EXPECT_EQ(error_key("", {"cell.kind=double"}), "");  // the default windows are not "given"
}

// A run directory's config.toml written before a key existed still describes the same run
// when the key's default is what the run used (a finished run is reused by a newer build);
// any written key with another value, or the new key set otherwise, makes it another run.
TEST(Config, ARunsConfigWithoutAKeyAddedSinceIsTheSameRunAtThatKeysDefault) {
  Config c;
  c.cell.kind = "double";
  const Config resolved = resolve_config(c);
  const std::string text = config_to_string(resolved);
  const std::string key_line = "divider_thickness = 0.0\n";
  const auto at = text.find(key_line);
  ASSERT_NE(at, std::string::npos) << text;
  std::string older = text;
  older.erase(at, key_line.size());  // as a build before cell.divider_thickness wrote it
  EXPECT_TRUE(same_config(text, resolved));
  EXPECT_TRUE(same_config(older, resolved));

  Config thick = c;
  thick.cell.divider_thickness = 1e-3;
  EXPECT_FALSE(same_config(older, resolve_config(thick)));

  std::string wider = older;
  const std::string width_line = "width = 0.025000000000000001\n";
  ASSERT_NE(wider.find(width_line), std::string::npos) << wider;
  wider.replace(wider.find(width_line), width_line.size(), "width = 0.026\n");
  EXPECT_FALSE(same_config(wider, resolved));
  // What a replaced run's notice names: the first key that differs, old -> new.
  EXPECT_EQ(first_config_difference(wider, resolved), "cell.width: 0.026 -> 0.025");
  // (the older file read as this build reads it: the key it lacks at its default)
  EXPECT_EQ(first_config_difference(older, resolve_config(thick)), "cell.divider_thickness: 0 -> 0.001");
  EXPECT_EQ(first_config_difference(text, resolved), "");
  EXPECT_FALSE(same_config(older + "\n[retired]\nkey = 1\n", resolved));  // unknown to this build
  EXPECT_EQ(first_config_difference(text + "\n[retired]\nkey = 1\n", resolved), "retired.key: 1 -> (absent)");
  // A derived value recorded otherwise than this build derives it (a changed formula): another
  // run, although reading the file back would derive the same value again.
  std::string other_dt = older;
  const auto derived_run = other_dt.find("[derived.run]");
  ASSERT_NE(derived_run, std::string::npos) << other_dt;
  const auto dt_at = other_dt.find("dt = ", derived_run);
  ASSERT_NE(dt_at, std::string::npos);
  other_dt.replace(dt_at, other_dt.find('\n', dt_at) - dt_at, "dt = 1.0e-06");
  EXPECT_FALSE(same_config(other_dt, resolved));
  EXPECT_FALSE(same_config("not toml [", resolved));
}

// Every shipped scenario reads and resolves (a user's first step with any of them), and the
// calibrated SJ-10 preset is the SJ-10 case with only the wall restitution changed.
TEST(Config, EveryShippedScenarioResolvesAndTheCalibratedPresetDiffersOnlyInTheWall) {
  const std::filesystem::path dir = std::filesystem::path(GRANSEG_TEST_SOURCE_DIR) / "scenarios";
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++n;
    EXPECT_NO_THROW(resolve_config(load_config(entry.path()))) << entry.path();
  }
  EXPECT_GE(n, 3u);
  Config preset = load_config(dir / "sj10_calibrated.toml");
  const Config sj10 = load_config(dir / "sj10.toml");
  EXPECT_EQ(preset.contact.wall.restitution, 0.95);
  preset.contact.wall.restitution = sj10.contact.wall.restitution;
  EXPECT_EQ(config_to_string(preset), config_to_string(sj10));
}
