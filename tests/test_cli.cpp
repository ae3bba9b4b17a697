// The binary as a user meets it: bad input exits non-zero with a message naming the key;
// a short run writes every output file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sys/wait.h>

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
  // The final state is readable back as an initial state, and the resolved config reruns.
  const Result again = run("run " + (dir / "config.toml").string() + " --out " + (dir / "again").string() +
                           " --set particles.initial_state=" + (dir / "final_state.csv").string());
  EXPECT_EQ(again.exit_code, 0) << again.output;
  std::filesystem::remove_all(dir);
}
