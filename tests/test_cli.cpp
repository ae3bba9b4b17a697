// The binary as a user meets it: bad input exits non-zero with a message naming the key;
// a short run writes every output file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

using namespace std::string_literals;

namespace {
struct Result {
  int exit_code;
  std::string output;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(GRANSEG_BINARY) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int status = pclose(pipe.release());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

const std::string kScenario = std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml";
}  // namespace

TEST(Cli, BadOverridesExitNonZeroNamingTheKey) {
  const auto out = (std::filesystem::temp_directory_path() / "granseg_cli_bad").string();
  for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
           {"particles.radius=-1", "particles.radius"},
           {"contact.particle.restitution=2", "contact.particle.restitution"},
           {"run.dt_fraction=0.5", "run.dt_fraction"},
           {"particles.count=1000000", "particles.count"},
           {"'virtual_windows=[{name=\"a\",center=0.2,width=0.01}]'", "virtual_windows[0].center"},
           {"run.no_such_key=1", "run.no_such_key"}}) {
    const Result r = run("run " + kScenario + " --out " + out + " --set " + set);
    EXPECT_NE(r.exit_code, 0) << set;
    EXPECT_NE(r.output.find(key), std::string::npos) << set << ": " << r.output;
    EXPECT_NE(r.output.find("config error"), std::string::npos) << r.output;
  }
}

TEST(Cli, ShortRunWritesEveryOutput) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_run";
  std::filesystem::remove_all(dir);
  const Result r = run("run " + kScenario + " --out " + dir.string() +
                       " --set run.duration=0.02 --set particles.count=200 --set run.progress_interval=0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"config.toml", "timeseries.csv", "profile.csv", "summary.json", "final_state.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  {
    // The resolved config names the build that wrote it: version, git describe, build type.
    std::ifstream in(dir / "config.toml");
    std::string first;
    std::getline(in, first);
    EXPECT_NE(first.find("granseg 0."), std::string::npos) << first;
    EXPECT_NE(first.find("(git "), std::string::npos) << first;
  }
  // The final state is readable back as an initial state, and the resolved config reruns.
  const Result again = run("run " + (dir / "config.toml").string() + " --out " + (dir / "again").string() +
                           " --set particles.initial_state=" + (dir / "final_state.csv").string());
  EXPECT_EQ(again.exit_code, 0) << again.output;
  std::filesystem::remove_all(dir);
}

TEST(Cli, FluxScanWritesOneRowPerCountAndWindow) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_flux";
  std::filesystem::remove_all(dir);
  const Result r = run("flux " + kScenario + " --counts 30,60 --jobs 2 --set run.duration=0.02 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "flux.csv");
  std::string line;
  int rows = -1;  // header
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 2 * 4);  // 2 counts x the scenario's 4 windows
  EXPECT_TRUE(std::filesystem::exists(dir / "runs" / "N00030" / "summary.json"));
  const Result bad = run("flux " + kScenario + " --counts 30,abc --out " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--counts"), std::string::npos) << bad.output;
}

TEST(Cli, ModelReportsCriticalNAndRejectsABadTableNamingTheLine) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_model";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    // F(N) = N (1000 - N): peak at 500, so N_c = 1000; tabulated at 50, 100, ..., 950.
    std::ofstream f(dir / "flux.csv");
    f << "N,window,rate,rate_stderr\n";
    for (int n = 50; n < 1000; n += 50) f << n << ",w," << n * (1000 - n) << ",1\n";
  }
  const Result r = run("model --flux " + (dir / "flux.csv").string() + " --smooth pchip --total 900 --duration 1 --bifurcation --out " +
                       (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream s(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  EXPECT_NEAR(summary["critical_total_N"].get<double>(), 1000.0, 1e-3);  // argmax of a flat maximum: ~sqrt(eps)
  EXPECT_EQ(summary["segregation"]["segregated"], false);                // 900 < N_c
  EXPECT_EQ(summary["fixed_points"].size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "bifurcation.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "timeseries.csv"));
  {
    std::ofstream f(dir / "bad.csv");
    f << "N,window,rate,rate_stderr\n100,w,1,0.1\n200,w,oops,0.1\n";
  }
  const Result bad = run("model --flux " + (dir / "bad.csv").string() + " --total 100 --duration 1 --out " +
                         (dir / "out2").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("line 3"), std::string::npos) << bad.output;
  const Result beyond = run("model --flux " + (dir / "flux.csv").string() + " --smooth pchip --total 5000 --duration 1 --out " +
                            (dir / "out3").string());
  EXPECT_NE(beyond.exit_code, 0);
  EXPECT_NE(beyond.output.find("exceeds the flux table"), std::string::npos) << beyond.output;
  // A rising F (as a window inside the cool-end cluster gives): no N_c, and a warning that says
  // what it may mean; the peaked table above gets none.
  ASSERT_TRUE(summary["warnings"].is_array());
  for (const auto& w : summary["warnings"]) EXPECT_EQ(w.get<std::string>().find("has no maximum"), std::string::npos);
  {
    std::ofstream f(dir / "rising.csv");
    f << "N,window,rate,rate_stderr\n";
    for (int n = 50; n < 1000; n += 50) f << n << ",w," << n << ",1\n";
  }
  const Result rising = run("model --flux " + (dir / "rising.csv").string() + " --smooth pchip --total 900 --duration 1 --out " +
                            (dir / "out4").string());
  ASSERT_EQ(rising.exit_code, 0) << rising.output;
  EXPECT_NE(rising.output.find("F(N) has no maximum up to N = 950"), std::string::npos) << rising.output;
  EXPECT_NE(rising.output.find("cool end"), std::string::npos) << rising.output;
  std::ifstream rs(dir / "out4" / "summary.json");
  EXPECT_TRUE(nlohmann::json::parse(rs)["critical_total_N"].is_null());
}

// model --dem compares a DEM run with the flux model of the table's conditions: a run of
// another drive or window position is refused, naming what differs.
TEST(Cli, ModelRefusesADemRunOfOtherConditionsThanTheFluxTable) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_model_dem";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "flux");
  {
    std::ofstream f(dir / "flux" / "flux.csv");
    f << "N,window,rate,rate_stderr\n";
    for (int n = 50; n < 1000; n += 50) f << n << ",x20mm," << n * (1000 - n) << ",1\n";
    // As granseg flux writes it: the single cell's drive and virtual windows.
    std::ofstream(dir / "flux" / "base_config.toml")
        << "[drive]\nfrequency = 10.0\namplitude = 3.0e-3\n\n[[virtual_windows]]\nname = 'x20mm'\ncenter = 0.02\n";
  }
  const std::string dem_run = "run " + std::string(GRANSEG_TEST_SOURCE_DIR) +
                              "/scenarios/double_cell_10hz.toml --set particles.count=400 --set run.duration=0.02 "
                              "--set run.progress_interval=0 --out ";
  ASSERT_EQ(run(dem_run + (dir / "same").string()).exit_code, 0);
  ASSERT_EQ(run(dem_run + (dir / "other").string() + " --set drive.frequency=7 --set window.center=0.025").exit_code, 0);
  const std::string model =
      "model --flux " + (dir / "flux" / "flux.csv").string() + " --smooth pchip --sample-interval 0.001 --dem ";
  const Result same = run(model + (dir / "same").string() + " --out " + (dir / "m_same").string());
  EXPECT_EQ(same.exit_code, 0) << same.output;
  const Result other = run(model + (dir / "other").string() + " --out " + (dir / "m_other").string());
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("pistons.right_1.frequency) 10 (flux table) against 7 (DEM run)"), std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("0.02 (flux table) against 0.025 (DEM run)"), std::string::npos) << other.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "m_other"));
  // The pistons as the run drove them, not drive.*: driven at 10 Hz by its pistons, it matches.
  ASSERT_EQ(run(dem_run + (dir / "by_pistons").string() +
                " --set drive.frequency=7 --set pistons.right_1.frequency=10 --set pistons.right_2.frequency=10")
                .exit_code,
            0);
  const Result by_pistons = run(model + (dir / "by_pistons").string() + " --out " + (dir / "m_by_pistons").string());
  EXPECT_EQ(by_pistons.exit_code, 0) << by_pistons.output;
}

// A profile whose errors cannot be estimated (fewer than two sampled blocks) says so.
TEST(Cli, AProfileWithoutSamplesToEstimateItsErrorsWarns) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_profile_warning";
  std::filesystem::remove_all(dir);
  const std::string base = "run " + kScenario + " --set particles.count=20 --set run.duration=0.01 --out ";
  const Result none = run(base + (dir / "none").string() + " --set measure.sample_interval=0.02");
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_NE(none.output.find("warning: the density profile has 0 samples in 0 of its blocks"), std::string::npos)
      << none.output;
  const Result enough = run(base + (dir / "enough").string());
  ASSERT_EQ(enough.exit_code, 0) << enough.output;
  EXPECT_EQ(enough.output.find("warning: the density profile"), std::string::npos) << enough.output;
}

// --plan over a directory of studies without a cost model of its own: the shipped one.
TEST(Cli, APlanOfStudiesWithoutACostModelUsesTheShippedOne) {
  const std::string studies = std::string(GRANSEG_TEST_SOURCE_DIR) + "/docs/reproduction/longer/studies";
  ASSERT_FALSE(std::filesystem::exists(studies + "/cost_model.toml"));
  const Result plan = run("reproduce --full --plan --studies " + studies);
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("cost model " + std::string(GRANSEG_TEST_SOURCE_DIR) + "/studies/cost_model.toml"),
            std::string::npos)
      << plan.output;
}

// A sweep run again: a finished run of another config is replaced with a notice naming the
// key; a run redone from t = 0 drops the failed_state.csv a guard left, which would mark it
// as stopped.
TEST(Cli, ASweepSaysWhichRunItReplacesAndARunRedoneLeavesNoStaleGuardState) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_sweep_replace";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& frequency) {
    std::ofstream(dir / "sweep.toml") << "base = \"" << kScenario << "\"\n[set]\n\"run.duration\" = 0.002\n"
                                      << "\"particles.count\" = 20\n[grid]\n\"drive.frequency\" = [" << frequency << "]\n";
  };
  const std::string sweep = "sweep " + (dir / "sweep.toml").string() + " --jobs 1 --out " + (dir / "out").string();
  write("10.0");
  ASSERT_EQ(run(sweep).exit_code, 0);
  write("12.0");
  const Result replaced = run(sweep);
  ASSERT_EQ(replaced.exit_code, 0) << replaced.output;
  EXPECT_NE(replaced.output.find("replacing the finished run in " + (dir / "out" / "runs" / "p000" / "s1").string() +
                                 ", of another config (drive.frequency: 10 -> 12)"),
            std::string::npos)
      << replaced.output;
  // As a guard leaves a run (no summary.json, a failed_state.csv), then the sweep changed.
  const auto run_dir = dir / "out" / "runs" / "p000" / "s1";
  std::filesystem::remove(run_dir / "summary.json");
  std::ofstream(run_dir / "failed_state.csv") << "x,y,z,vx,vy,vz,wx,wy,wz\n";
  write("14.0");
  ASSERT_EQ(run(sweep).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(run_dir / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(run_dir / "failed_state.csv"));
}

// Bad input files as users produce them: each exits non-zero with a message naming the problem,
// never a crash (exit codes above 128 would be a signal).
TEST(Cli, BadInputFilesGiveAClearErrorAndNoCrash) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_cli_badfiles";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    return (dir / name).string();
  };
  const std::string csv_header = "x,y,z,vx,vy,vz,wx,wy,wz\n";
  struct Case {
    std::string args, mentions;
  };
  const std::vector<Case> cases{
      {file("truncated.toml", "[run]\nduration = "), "TOML syntax error at line 2"},
      {file("wrong_type.toml", "[particles]\ncount = \"many\"\n"), "particles.count"},
      {file("nan.toml", "[drive]\nfrequency = nan\n"), "drive.frequency"},
      {file("huge.toml", "[particles]\ncount = 1000000000000\n"), "particles.count"},
      {file("garbage.toml", std::string("\x00\xff\xfe[[[\x01", 8)), "TOML syntax error"},
      {file("unknown_table.toml", "[partcles]\ncount = 10\n"), "partcles"},
      {kScenario + " --set particles.initial_state=" + file("empty.csv", ""), "empty file"},
      {kScenario + " --set particles.initial_state=" + file("columns.csv", "x,y,z\n0.01,0.01,0.01\n"),
       "missing column 'vx'"},
      {kScenario + " --set particles.initial_state=" + file("short.csv", csv_header + "0.01,0.01\n"),
       "expected 9 fields"},
      {kScenario + " --set particles.initial_state=" + file("nan.csv", csv_header + "0.01,0.01,nan,0,0,0,0,0,0\n"),
       "not a finite number"},
  };
  for (const auto& c : cases) {
    const Result r = run("run " + c.args + " --out " + (dir / "out").string() + " --set run.duration=0.001");
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_LT(r.exit_code, 128) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.mentions), std::string::npos) << c.args << ": " << r.output;
  }
}

// ---------------------------------------------------------------------------------------------
// The CLI table: every usage error exits 2 with a message a user can act on, and a refused
// command leaves no file or directory behind.
namespace {
namespace fs = std::filesystem;

const std::string kShortRun = " --set run.duration=0.02 --set particles.count=200 --set run.progress_interval=0";

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_cli_table_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// F(N) = N (1000 - N) at N = 50, 100, ..., 950.
std::string write_parabola_flux_table(const fs::path& dir) {
  std::ofstream f(dir / "flux.csv");
  f << "N,window,rate,rate_stderr\n";
  for (int n = 50; n < 1000; n += 50) f << n << ",w," << n * (1000 - n) << ",1\n";
  return (dir / "flux.csv").string();
}

struct UsageCase {
  std::string what;     // the mistake, as a user makes it
  std::string args;     // OUT stands for a directory that must not be created
  std::string mention;  // the message must say this
};
}  // namespace

TEST(CliTable, EveryUsageErrorExitsTwoAndCreatesNothing) {
  const fs::path dir = scratch("usage");
  const std::string flux = write_parabola_flux_table(dir);
  const std::string csv_header = "x,y,z,vx,vy,vz,wx,wy,wz\n";
  std::ofstream(dir / "columns.csv") << "x,y,z\n0.01,0.01,0.01\n";
  fs::create_symlink(dir / "no_such_target", dir / "dangling");
  std::ofstream(dir / "three.csv") << csv_header << "0.01,0.01,0.01,0,0,0,0,0,0\n0.02,0.01,0.01,0,0,0,0,0,0\n"
                                   << "0.03,0.01,0.01,0,0,0,0,0,0\n";
  // R = 0.5 mm: centres 0.8 mm apart overlap by 0.4 R; a centre 0.3 mm from the wall z = 0 too
  // (the guard's limit, run.max_overlap_fraction, is 0.2 R).
  std::ofstream(dir / "overlap.csv") << csv_header << "0.01,0.01,0.01,0,0,0,0,0,0\n0.0108,0.01,0.01,0,0,0,0,0,0\n";
  std::ofstream(dir / "in_wall.csv") << csv_header << "0.01,0.01,0.0003,0,0,0,0,0,0\n0.02,0.01,0.01,0,0,0,0,0,0\n";
  fs::create_directories(dir / "a_run");  // what granseg run writes first
  std::ofstream(dir / "a_run" / "config.toml") << "[run]\nduration = 1.0\n";
  const std::string a_run = (dir / "a_run").string();
  const std::string holds_a_run = a_run + " holds a run of granseg run (config.toml)";
  fs::create_directories(dir / "no_run");
  const std::vector<UsageCase> cases{
      {"nothing to run", "run", "needs a config file and --out DIR"},
      {"a config that does not exist (CLI11: 105)", "run /no/such/file.toml --out OUT", "/no/such/file.toml"},
      {"no --out (CLI11: 106)", "run " + kScenario, "needs --out DIR"},
      {"--out a symbolic link to nothing", "run " + kScenario + " --out " + (dir / "dangling").string(),
       "is a symbolic link to nothing"},
      {"--out under a file", "sweep " + kScenario + " --out " + (dir / "columns.csv" / "sub").string(),
       "cannot be created: " + (dir / "columns.csv").string() + " is not a directory"},
      {"flux --out a file", "flux " + kScenario + " --counts 30 --out " + (dir / "columns.csv").string(),
       "is a file, not a directory"},
      {"--resume with a config (CLI11: 108)", "run " + kScenario + " --resume " + dir.string(), "takes no config"},
      {"an unknown flag (CLI11: 109)", "run " + kScenario + " --out OUT --frobnicate", "--frobnicate"},
      {"no subcommand", "", "subcommand"},
      {"a subcommand misspelt", "rnu " + kScenario + " --out OUT", "unknown subcommand 'rnu' (the subcommands: run,"},
      {"reproduce without a mode", "reproduce --out OUT", "needs --quick (short runs) or --full"},
      {"reproduce with both modes", "reproduce --quick --full --out OUT", "not both"},
      {"--jobs below 0", "flux " + kScenario + " --counts 30 --jobs -1 --out OUT", "--jobs"},
      {"a missing initial state", "run " + kScenario + " --out OUT --set particles.initial_state=/no/such.csv",
       "/no/such.csv"},
      {"an initial state without the velocity columns",
       "run " + kScenario + " --out OUT --set particles.initial_state=" + (dir / "columns.csv").string(),
       "missing column 'vx'"},
      {"an initial state with another particle count",
       "run " + kScenario + " --out OUT --set particles.initial_state=" + (dir / "three.csv").string(),
       "holds 3 particles"},
      {"an initial state with two particles overlapping",
       "run " + kScenario + " --out OUT --set particles.count=2 --set particles.initial_state=" +
           (dir / "overlap.csv").string(),
       "particles 0 and 1 at (0.01, 0.01, 0.01) and (0.0108, 0.01, 0.01) m overlap by 0.4 R"},
      {"an initial state with a particle in a wall",
       "run " + kScenario + " --out OUT --set particles.count=2 --set particles.initial_state=" +
           (dir / "in_wall.csv").string(),
       "particle 0 at (0.01, 0.01, 0.0003) m overlaps wall 'bottom_z0' by 0.4 R"},
      {"virtual windows in a double cell", "run " + kScenario + " --out OUT --set cell.kind=double", "virtual_windows"},
      {"a model total beyond the flux table",
       "model --flux " + flux + " --smooth pchip --total 5000 --duration 1 --out OUT", "exceeds the flux table"},
      {"an initial N_1 above the total",
       "model --flux " + flux + " --smooth pchip --total 500 --n1 900 --duration 1 --out OUT", "--n1"},
      {"a negative model total", "model --flux " + flux + " --total -5 --duration 1 --out OUT", "must be > 0"},
      {"flux into a run's directory", "flux " + kScenario + " --counts 30 --out " + a_run, holds_a_run},
      {"sweep into a run's directory", "sweep " + kScenario + " --out " + a_run, holds_a_run},
      {"model into a run's directory (its summary.json)",
       "model --flux " + flux + " --smooth pchip --total 500 --duration 1 --out " + a_run, holds_a_run},
      {"plot a directory that holds no run", "plot " + (dir / "no_run").string(), "has no summary.json (not a finished run directory)"},
      {"a sample interval longer than the duration",
       "model --flux " + flux + " --smooth pchip --total 500 --duration 1 --sample-interval 2 --out OUT",
       "--sample-interval"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir / "out";
    std::string args = c.args;
    if (const auto at = args.find("OUT"); at != std::string::npos) args.replace(at, 3, out.string());
    const Result r = run(args);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.mention), std::string::npos) << c.what << ": " << r.output;
    // A limit printed in full ("0.000000 to 179769313486231570...") is not a message.
    EXPECT_EQ(r.output.find("1797693"), std::string::npos) << c.what << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": left " << out;
  }
}

TEST(CliTable, RunNeverReplacesARunWithoutOverwrite) {
  const fs::path dir = scratch("overwrite");
  const fs::path out = dir / "run";
  const std::string first = "run " + kScenario + " --out " + out.string() + kShortRun;
  ASSERT_EQ(run(first).exit_code, 0);
  const std::string summary = slurp(out / "summary.json");

  // Into the finished run: refused, naming the directory and what it holds; nothing changes.
  const Result again = run("run " + kScenario + " --out " + out.string() + kShortRun + " --set run.seed=2");
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find(out.string()), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("finished run"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(slurp(out / "summary.json"), summary);

  // --resume of the finished run: complete, and nothing is rewritten.
  const Result resumed = run("run --resume " + out.string());
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("finished run"), std::string::npos) << resumed.output;
  EXPECT_EQ(slurp(out / "summary.json"), summary);

  // --overwrite with a config that fails its checks: the old run stays as it was.
  const Result refused = run("run " + kScenario + " --out " + out.string() + kShortRun +
                             " --overwrite --set particles.initial_state=/no/such.csv");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_EQ(slurp(out / "summary.json"), summary);

  // With --overwrite the new run replaces the old one, leftovers included.
  std::ofstream(out / "failed_state.csv") << "x,y,z,vx,vy,vz,wx,wy,wz\n";
  std::ofstream(out / "profile.png") << "a figure of the old run";
  std::ofstream(out / "notes.txt") << "the user's own file";
  const Result replaced = run("run " + kScenario + " --out " + out.string() + kShortRun + " --set run.seed=2 --overwrite");
  ASSERT_EQ(replaced.exit_code, 0) << replaced.output;
  EXPECT_NE(slurp(out / "summary.json"), summary);
  EXPECT_FALSE(fs::exists(out / "failed_state.csv"));
  EXPECT_FALSE(fs::exists(out / "profile.png"));  // granseg plot's figure of the run replaced
  EXPECT_TRUE(fs::exists(out / "notes.txt"));

  // An interrupted run (config.toml, a checkpoint, no summary.json) points to --resume.
  fs::remove(out / "summary.json");
  const Result interrupted = run(first);
  EXPECT_EQ(interrupted.exit_code, 2) << interrupted.output;
  EXPECT_NE(interrupted.output.find("interrupted run"), std::string::npos) << interrupted.output;
  EXPECT_NE(interrupted.output.find("granseg run --resume " + out.string()), std::string::npos) << interrupted.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  // A file given as --out.
  std::ofstream(dir / "a_file") << "x";
  const Result file = run("run " + kScenario + " --out " + (dir / "a_file").string() + kShortRun);
  EXPECT_EQ(file.exit_code, 2) << file.output;
  EXPECT_NE(file.output.find("not a directory"), std::string::npos) << file.output;
}

TEST(CliTable, AResumedRunReportsTheWallTimeAndSpeedOfAllItsSegments) {
  const fs::path out = scratch("segments") / "run";
  // Long enough (0.1-1 s of wall) that stepping, not writing the outputs, takes the time.
  ASSERT_EQ(run("run " + kScenario + " --out " + out.string() + kShortRun + " --set run.duration=0.3").exit_code, 0);
  const auto whole = nlohmann::json::parse(slurp(out / "summary.json"));
  // Lose the summary: the run's final checkpoint is then where a resume goes on from, with
  // all the steps already done by the first segment.
  fs::remove(out / "summary.json");
  const Result resumed = run("run --resume " + out.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const auto again = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(again["run_segments"], 2);
  EXPECT_GE(again["wall_time_s"].get<double>(), 0.5 * whole["wall_time_s"].get<double>());
  const double particle_steps = 200.0 * again["steps"].get<double>();
  EXPECT_NEAR(again["particle_steps_per_second"].get<double>() * again["wall_time_s"].get<double>(), particle_steps,
              1e-9 * particle_steps);
}

TEST(CliTable, AnEmptyConfigFileSaysEveryKeyTakesItsDefault) {
  const fs::path dir = scratch("empty");
  std::ofstream(dir / "empty.toml") << "";
  const Result r = run("run " + (dir / "empty.toml").string() + " --out " + (dir / "out").string() +
                       " --set run.duration=0.002 --set run.progress_interval=0");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sets no keys"), std::string::npos) << r.output;
  // A config that sets a key says nothing of the kind.
  const Result set = run("run " + kScenario + " --out " + (dir / "out2").string() + kShortRun);
  EXPECT_EQ(set.exit_code, 0) << set.output;
  EXPECT_EQ(set.output.find("sets no keys"), std::string::npos) << set.output;
}

TEST(CliTable, AFluxTableRowAtNZeroIsAcceptedWhenItsRateIsZero) {
  const fs::path dir = scratch("origin");
  {
    std::ofstream f(dir / "flux.csv");
    f << "N,window,rate,rate_stderr\n0,w,0,0\n";
    for (int n = 50; n < 1000; n += 50) f << n << ",w," << n * (1000 - n) << ",1\n";
  }
  const Result ok = run("model --flux " + (dir / "flux.csv").string() + " --smooth pchip --total 900 --duration 1 --out " +
                        (dir / "out").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  // One version string everywhere: the model's summary names the build as a run's does.
  const auto model_summary = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_NE(model_summary["granseg_version"].get<std::string>().find("(git "), std::string::npos);
  std::ofstream(dir / "bad.csv") << "N,window,rate,rate_stderr\n0,w,5,1\n100,w,9,1\n200,w,12,1\n300,w,8,1\n";
  const Result bad = run("model --flux " + (dir / "bad.csv").string() + " --smooth pchip --total 200 --duration 1 --out " +
                         (dir / "out2").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("N = 0"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

TEST(CliTable, HelpGivesAnExamplePerSubcommandAndNoCli11Noise) {
  const Result top = run("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("scenarios"), std::string::npos) << top.output;
  EXPECT_NE(top.output.find("docs/config.md"), std::string::npos) << top.output;
  for (const char* sub : {"run", "plot", "flux", "model", "sweep", "reproduce", "config-reference"}) {
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("Example"), std::string::npos) << sub << ": " << r.output;
    EXPECT_EQ(r.output.find("Excludes:"), std::string::npos) << sub << ": " << r.output;
  }
  EXPECT_NE(run("flux --help").output.find("runs/N00200"), std::string::npos);
  EXPECT_NE(run("sweep --help").output.find("runs/<point>/s<seed>"), std::string::npos);
  EXPECT_NE(run("flux --help").output.find("0 (the default): one per core"), std::string::npos);
}

TEST(Cli, ReproducePlanPrintsTheCostAndRunsNothing) {
  const fs::path out = fs::temp_directory_path() / "granseg_cli_plan_out";
  fs::remove_all(out);
  const std::string studies = std::string(GRANSEG_TEST_SOURCE_DIR) + "/tests/data/tiny_studies";
  const std::string model = std::string(GRANSEG_TEST_SOURCE_DIR) + "/studies/cost_model.toml";
  const Result r = run("reproduce --quick --plan --studies " + studies + " --cost-model " + model + " --jobs 2 --out " +
                       out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| **total** |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("on 2 cores"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));  // a plan writes nothing
  const Result bad = run("reproduce --full --plan --studies " + studies + " --cost-model /nonexistent.toml");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--cost-model"), std::string::npos) << bad.output;
}
