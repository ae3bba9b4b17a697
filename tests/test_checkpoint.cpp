// Checkpoints and resume, signals and guards, through the binary as a user meets them: a run
// killed (SIGKILL) at a random moment and resumed ends bitwise as the uninterrupted run; SIGTERM
// leaves a checkpoint and a resumable directory; a damaged or foreign checkpoint is refused.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "measure/containment_guard.hpp"
#include "test_helpers.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kDoubleCell = std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/sj10.toml";

// A small double cell with every observer (snapshots too), a few seconds of wall time.
std::vector<std::string> run_args(const fs::path& dir) {
  return {"run", kDoubleCell, "--out", dir.string(), "--set", "particles.count=200", "--set", "run.duration=1.2",
          "--set", "run.checkpoint_interval=0.1", "--set", "run.snapshot_interval=0.25", "--set",
          "run.output_interval=0.01", "--set", "run.progress_interval=0"};
}

struct Child {
  pid_t pid;
};

Child spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{GRANSEG_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, GRANSEG_BINARY, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0);
  return {pid};
}

// Exit code, or 128 + signal for a process killed by a signal.
int wait_for(Child c) {
  int status = 0;
  waitpid(c.pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

int run_to_end(const std::vector<std::string>& args, const fs::path& log) { return wait_for(spawn(args, log)); }

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What must be bitwise equal between an interrupted-and-resumed run and an uninterrupted one.
void expect_same_run(const fs::path& a, const fs::path& b) {
  for (const char* f : {"final_state.csv", "timeseries.csv", "profile.csv", "snapshots/snapshot_index.csv",
                        "snapshots/snapshot_000004.vtk"}) {
    EXPECT_EQ(read(a / f), read(b / f)) << f;
  }
  const auto sa = nlohmann::json::parse(read(a / "summary.json")), sb = nlohmann::json::parse(read(b / "summary.json"));
  for (const char* key : {"segregation", "compartments", "energy", "steps", "neighbor_list_builds"}) {
    EXPECT_EQ(sa[key], sb[key]) << key;
  }
}

struct Reference {
  fs::path dir;
  double wall_seconds;
};

// One per test (ctest runs the tests in parallel, each in its own process).
Reference reference_run(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_ckpt_reference_" + tag);
  fs::remove_all(dir);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run_to_end(run_args(dir), dir.string() + ".log"), 0);
  return Reference{dir, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

}  // namespace

TEST(Checkpoint, KilledAtARandomMomentAndResumedGivesBitwiseTheSameRun) {
  const Reference ref = reference_run("kill");
  const fs::path dir = fs::temp_directory_path() / "granseg_ckpt_kill";
  std::random_device rd;
  double fraction = std::uniform_real_distribution<double>(0.15, 0.85)(rd);
  // The machine may be busier than during the reference run: if the run finished before the
  // kill, try again sooner.
  int rc = 0;
  for (int attempt = 0; attempt < 4 && rc != 128 + SIGKILL; ++attempt, fraction /= 3.0) {
    fs::remove_all(dir);
    const auto delay = std::chrono::duration<double>(fraction * ref.wall_seconds);
    std::cout << "SIGKILL after " << delay.count() << " s of a " << ref.wall_seconds << " s run\n";
    const Child c = spawn(run_args(dir), dir.string() + ".log");
    std::this_thread::sleep_for(delay);
    kill(c.pid, SIGKILL);
    rc = wait_for(c);
  }
  ASSERT_EQ(rc, 128 + SIGKILL) << "every run ended before it was killed";
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  ASSERT_EQ(run_to_end({"run", "--resume", dir.string()}, dir.string() + ".resume.log"), 0)
      << read(dir.string() + ".resume.log");
  expect_same_run(ref.dir, dir);
}

TEST(Checkpoint, SigtermLeavesACheckpointAndAResumableDirectory) {
  const Reference ref = reference_run("term");
  const fs::path dir = fs::temp_directory_path() / "granseg_ckpt_term";
  fs::remove_all(dir);
  const fs::path log = dir.string() + ".log";
  const Child c = spawn(run_args(dir), log);
  // Once the first periodic checkpoint exists the run is well under way.
  for (int i = 0; i < 2000 && !fs::exists(dir / "checkpoint.bin"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(c.pid, SIGTERM);
  const int rc = wait_for(c);
  if (rc == 0) GTEST_SKIP() << "the run finished before SIGTERM arrived";
  EXPECT_EQ(rc, 128 + SIGTERM);
  const std::string message = read(log);
  EXPECT_NE(message.find("SIGTERM"), std::string::npos) << message;
  EXPECT_NE(message.find("granseg run --resume " + dir.string()), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));  // not finished, so not claimed as finished
  EXPECT_FALSE(fs::exists(dir / "checkpoint.bin.tmp"));
  ASSERT_EQ(run_to_end({"run", "--resume", dir.string()}, dir.string() + ".resume.log"), 0)
      << read(dir.string() + ".resume.log");
  expect_same_run(ref.dir, dir);
}

TEST(Checkpoint, DamagedOrForeignCheckpointsAreRefusedWithAMessage) {
  const Reference ref = reference_run("damaged");
  const fs::path dir = fs::temp_directory_path() / "granseg_ckpt_damaged";
  fs::remove_all(dir);
  fs::copy(ref.dir, dir, fs::copy_options::recursive);
  fs::remove(dir / "summary.json");  // unfinished, so --resume reads the checkpoint (a finished run is left alone)
  const std::string good = read(dir / "checkpoint.bin");
  ASSERT_GT(good.size(), 1000u);
  const auto resume_output = [&] {
    const fs::path log = dir.string() + ".log";
    const int rc = run_to_end({"run", "--resume", dir.string()}, log);
    return std::make_pair(rc, read(log));
  };
  const auto write = [&](const std::string& bytes) { std::ofstream(dir / "checkpoint.bin", std::ios::binary) << bytes; };

  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  write(flipped);
  auto [rc1, out1] = resume_output();
  EXPECT_NE(rc1, 0);
  EXPECT_NE(out1.find("checksum"), std::string::npos) << out1;

  write(good.substr(0, good.size() / 3));
  auto [rc2, out2] = resume_output();
  EXPECT_NE(rc2, 0);
  EXPECT_NE(out2.find("damaged"), std::string::npos) << out2;

  // The checkpoint of another config (a different seed in config.toml).
  write(good);
  std::string config = read(dir / "config.toml");
  const auto at = config.find("seed = 1");
  ASSERT_NE(at, std::string::npos);
  config.replace(at, 8, "seed = 2");
  std::ofstream(dir / "config.toml") << config;
  // config.toml edited after the checkpoint: continuing would mix two runs.
  auto [rc3, out3] = resume_output();
  EXPECT_NE(rc3, 0) << out3;
  EXPECT_NE(out3.find("another config"), std::string::npos) << out3;
}

TEST(Guards, NonFiniteStateStopsTheRunNamingTheParticle) {
  using namespace granseg;
  System s = granseg::testing::make_system({{Vec3{0.005, 0.0, 0.0}, Vec3{}, Vec3{}}, {Vec3{0.01, 0.0, 0.0}, Vec3{}, Vec3{}}},
                               {granseg::testing::plane(0, +1, 0.0), granseg::testing::plane(0, -1, 0.015)}, granseg::testing::material(0.8),
                               granseg::testing::material(0.8), 1e-6);
  EXPECT_NO_THROW(ContainmentGuard::check_now(s));
  s.edit_particles().vy[1] = std::nan("");
  try {
    ContainmentGuard::check_now(s);
    ADD_FAILURE() << "NaN velocity passed the guard";
  } catch (const ContainmentError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 1 has a non-finite state"), std::string::npos) << e.what();
  }
}

TEST(Guards, AnOverlapBeyondTheLimitStopsTheRunWithTheStateSaved) {
  const fs::path dir = fs::temp_directory_path() / "granseg_guard_overlap";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    // Two particles (R = 0.5 mm, m = 2.36e-6 kg, k = 1e4 N/m) meeting head-on at 16 m/s: the
    // undamped overlap would peak at v sqrt(m / 2k) = 0.17 mm = 0.35 R, beyond the limit 0.2 R.
    // (An initial state that already overlaps so is refused before the run.)
    std::ofstream csv(dir / "start.csv");
    csv << "x,y,z,vx,vy,vz,wx,wy,wz\n0.0390,0.0125,0.0125,8,0,0,0,0,0\n0.0410,0.0125,0.0125,-8,0,0,0,0,0\n";
  }
  const fs::path out = dir / "run", log = dir / "log";
  const int rc = run_to_end({"run", std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml", "--out",
                             out.string(), "--set", "particles.count=2", "--set",
                             "particles.initial_state=" + (dir / "start.csv").string(), "--set", "run.duration=0.01"},
                            log);
  EXPECT_EQ(rc, 3);
  const std::string message = read(log);
  EXPECT_NE(message.find("run.max_overlap_fraction"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(out / "failed_state.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // Resumed, or run again into the same directory, it would stop at the same step: refused.
  EXPECT_EQ(run_to_end({"run", "--resume", out.string()}, log), 2);
  EXPECT_NE(read(log).find("a guard stopped (failed_state.csv)"), std::string::npos) << read(log);
  EXPECT_EQ(run_to_end({"run", std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml", "--out",
                        out.string(), "--set", "particles.count=2", "--set",
                        "particles.initial_state=" + (dir / "start.csv").string()},
                       log),
            2);
  EXPECT_NE(read(log).find("a guard stopped (failed_state.csv)"), std::string::npos) << read(log);
}

TEST(Checkpoint, IndicesOutOfRangeAreRefusedNotFollowed) {
  using namespace granseg;
  // Two touching particles between two walls: non-empty neighbour and wall lists.
  const auto make = [] {
    return granseg::testing::make_system(
        {{Vec3{0.0005, 0.0, 0.0}, Vec3{}, Vec3{}}, {Vec3{0.00149, 0.0, 0.0}, Vec3{}, Vec3{}}},
        {granseg::testing::plane(0, +1, 0.0), granseg::testing::plane(0, -1, 0.015)}, granseg::testing::material(0.8),
        granseg::testing::material(0.8), 1e-6);
  };
  System a = make();
  StateArchive out = StateArchive::for_writing();
  a.checkpoint(out);
  {
    System b = make();
    StateArchive in = StateArchive::for_reading(out.bytes(), "test");
    EXPECT_NO_THROW(b.checkpoint(in));
  }
  for (const std::string tag : {"neighbors.first", "walls.entry_start", "walls.entry_particle"}) {
    std::string bytes = out.bytes();
    const auto at = bytes.find(tag);
    ASSERT_NE(at, std::string::npos) << tag;
    std::uint64_t count = 0;
    std::memcpy(&count, bytes.data() + at + tag.size() + 4, sizeof count);
    ASSERT_GT(count, 0u) << tag << " is empty; the test needs an entry";
    const std::uint32_t bad = 40;  // not a particle (2), nor the start (0) of the wall entry runs
    std::memcpy(bytes.data() + at + tag.size() + 12, &bad, sizeof bad);
    System b = make();
    StateArchive in = StateArchive::for_reading(bytes, "test");
    EXPECT_THROW(b.checkpoint(in), CheckpointError) << tag;
  }
}

// The cell sort moves only the flagged entries of the contact sums, so a checkpoint whose sum
// of a particle without a contact is not +0.0 is refused, not carried into another particle.
TEST(Checkpoint, ASumWithoutItsContactIsRefused) {
  using namespace granseg;
  // Two touching particles and a free one between two walls.
  const auto make = [] {
    return granseg::testing::make_system({{Vec3{0.0005, 0.0, 0.0}, Vec3{}, Vec3{}},
                                          {Vec3{0.00149, 0.0, 0.0}, Vec3{}, Vec3{}},
                                          {Vec3{0.008, 0.0, 0.0}, Vec3{}, Vec3{}}},
                                         {granseg::testing::plane(0, +1, 0.0), granseg::testing::plane(0, -1, 0.015)},
                                         granseg::testing::material(0.8), granseg::testing::material(0.8), 1e-6);
  };
  System a = make();
  StateArchive out = StateArchive::for_writing();
  a.checkpoint(out);
  std::string bytes = out.bytes();
  const std::string tag = "particles.fx";
  const auto at = bytes.find(tag);
  ASSERT_NE(at, std::string::npos);
  std::uint64_t count = 0;
  std::memcpy(&count, bytes.data() + at + tag.size() + 4, sizeof count);
  ASSERT_EQ(count, 3u);
  for (std::uint64_t k = 0; k < count; ++k) {  // every entry, the free particle's among them
    const double stale = 1e-9;
    std::memcpy(bytes.data() + at + tag.size() + 12 + 8 * k, &stale, sizeof stale);
  }
  System b = make();
  StateArchive in = StateArchive::for_reading(bytes, "test");
  try {
    b.checkpoint(in);
    ADD_FAILURE() << "a stale sum was restored";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("not +0.0, without a contact"), std::string::npos) << e.what();
  }
}

namespace {
// run.until_steady on a small soft cell that stops by its plateau rule at about 5 s of
// simulated time (tests/test_until_steady.cpp has the physics), checkpointing every 0.25 s.
std::vector<std::string> until_steady_args(const fs::path& dir) {
  std::vector<std::string> a{"run", kDoubleCell, "--out", dir.string()};
  for (const char* s : {"particles.count=150", "cell.length=0.04", "drive.frequency=30", "drive.amplitude=3e-3",
                        "contact.particle.stiffness=1e3", "contact.wall.stiffness=1e3", "run.dt_fraction=0.2",
                        "run.snapshot_interval=0", "run.progress_interval=0", "pistons.right_2.amplitude=0",
                        "run.until_steady=true", "run.min_duration=3", "run.max_duration=12",
                        "run.checkpoint_interval=0.25"}) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

// The last time in DIR/timeseries.csv (flushed at each checkpoint), or -1.
double last_row_time(const fs::path& dir) {
  std::ifstream in(dir / "timeseries.csv");
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.back() != ',') last = line;
  try {
    return last.empty() ? -1.0 : std::stod(last.substr(0, last.find(',')));
  } catch (const std::exception&) {
    return -1.0;  // the header, or a row cut short
  }
}

// Until the run in DIR has checkpointed past simulated time t, finished, or 2 minutes passed
// (a run that died: the test then fails on its exit status).
void wait_until_past(const fs::path& dir, double t) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (last_row_time(dir) < t && !fs::exists(dir / "summary.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

void expect_same_adaptive_run(const fs::path& a, const fs::path& b) {
  for (const char* f : {"final_state.csv", "timeseries.csv", "profile.csv"}) EXPECT_EQ(read(a / f), read(b / f)) << f;
  const auto sa = nlohmann::json::parse(read(a / "summary.json")), sb = nlohmann::json::parse(read(b / "summary.json"));
  for (const char* key : {"stop", "steps", "simulated_time", "steady_interval", "profile", "segregation", "compartments",
                          "energy"}) {
    EXPECT_EQ(sa[key], sb[key]) << key;
  }
  EXPECT_EQ(sa["stop"]["reason"], "plateau_segregated");  // the case stops early, so the stop step is the rule's
}
}  // namespace

// A run that decides its own end, stopped (SIGTERM) after its first checks and resumed, stops
// at the same step with the same outputs as the uninterrupted run: the checks and their
// outcome are part of the checkpoint, and the schedule is in the run's own steps.
TEST(Checkpoint, AnAdaptiveRunStoppedAndResumedStopsAtTheSameStepBitwise) {
  const fs::path ref = fs::temp_directory_path() / "granseg_ckpt_until_steady_reference";
  const fs::path dir = fs::temp_directory_path() / "granseg_ckpt_until_steady";
  fs::remove_all(ref);
  fs::remove_all(dir);
  ASSERT_EQ(run_to_end(until_steady_args(ref), ref.string() + ".log"), 0) << read(ref.string() + ".log");
  const double stop = nlohmann::json::parse(read(ref / "summary.json"))["stop"]["time"].get<double>();
  ASSERT_GT(stop, 3.3) << "the reference must make checks before it stops";

  const Child c = spawn(until_steady_args(dir), dir.string() + ".log");
  // Past the first check (at 3 s), before the stop: the restored state holds checks already made.
  wait_until_past(dir, 3.05);
  kill(c.pid, SIGTERM);
  const int rc = wait_for(c);
  if (rc == 0) GTEST_SKIP() << "the run finished before SIGTERM arrived";
  ASSERT_EQ(rc, 128 + SIGTERM) << read(dir.string() + ".log");
  ASSERT_EQ(run_to_end({"run", "--resume", dir.string()}, dir.string() + ".resume.log"), 0)
      << read(dir.string() + ".resume.log");
  const auto resumed = nlohmann::json::parse(read(dir / "summary.json"));
  EXPECT_EQ(resumed["run_segments"], 2);
  expect_same_adaptive_run(ref, dir);

  // Killed at any moment (SIGKILL: only the periodic checkpoints to go on from) and resumed.
  fs::remove_all(dir);
  const Child k = spawn(until_steady_args(dir), dir.string() + ".log");
  wait_until_past(dir, 3.5);
  kill(k.pid, SIGKILL);
  if (wait_for(k) == 0) GTEST_SKIP() << "the run finished before SIGKILL arrived";
  ASSERT_EQ(run_to_end({"run", "--resume", dir.string()}, dir.string() + ".resume.log"), 0)
      << read(dir.string() + ".resume.log");
  expect_same_adaptive_run(ref, dir);
}
