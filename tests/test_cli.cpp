// The binary as a user meets it: bad input exits non-zero with a message naming the key;
// a short run writes every output file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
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
