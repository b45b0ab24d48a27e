// `autocast render` end to end: a Single and an AutoCast run of one configuration drawn side by side
// (PNG) and over the whole run (MP4), and bad input rejected with one line, exit 2 and no file.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/render/bev_canvas.h"
#include "results/store.h"
#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;
using autocast::test::CliResult;
using autocast::test::run_cli;

// A short red-light configuration (the run stops at the timeout), once per mode.
const std::string kConfig = "--scenario red_light --set delta_s=0 --set timeout_s=4";

struct StoredRuns {
  fs::path dir;
  fs::path db;
  std::string single_id, autocast_id;
  double longest_sim_s = 0;
};

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    runs_.db = autocast::test::fresh_temp_path("autocast_render_test", "runs.sqlite");
    runs_.dir = runs_.db.parent_path();
    for (const char* mode : {"single", "autocast"}) {
      const CliResult r = run_cli("run " + kConfig + " --set mode=" + mode + " --json --db " + runs_.db.string());
      ASSERT_EQ(r.code, 0) << r.out;
      const auto j = nlohmann::json::parse(r.out);
      (std::string(mode) == "single" ? runs_.single_id : runs_.autocast_id) = j["run_id"].get<std::string>();
      runs_.longest_sim_s = std::max(runs_.longest_sim_s, j["sim_s"].get<double>());
    }
  }
  static fs::path out(const std::string& name) {
    const fs::path p = runs_.dir / name;
    fs::remove(p);
    return p;
  }
  static std::string render(const std::string& run, const fs::path& file, const std::string& extra = "") {
    return "render --db " + runs_.db.string() + " --run " + run + " --out " + file.string() + " " + extra;
  }
  // Nothing but the inputs in the directory: no output and no partial file.
  static void expect_nothing_written(const fs::path& file) {
    EXPECT_FALSE(fs::exists(file)) << file;
    for (const auto& e : fs::directory_iterator(runs_.dir))
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
  static StoredRuns runs_;
};
StoredRuns Render::runs_;

TEST_F(Render, PngShowsSingleAndAutocastSideBySide) {
  const fs::path pair = out("pair.png"), alone = out("alone.png");
  const CliResult a = run_cli(render(runs_.autocast_id, pair));
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_NE(a.out.find("2 panel(s)"), std::string::npos) << a.out;
  const CliResult b = run_cli(render(runs_.autocast_id, alone, "--alone"));
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("1 panel(s)"), std::string::npos) << b.out;
  auto two = autocast::perception::read_image(pair.string());
  auto one = autocast::perception::read_image(alone.string());
  ASSERT_TRUE(two.ok()) << two.error().message;
  ASSERT_TRUE(one.ok()) << one.error().message;
  // The red-light view is about square, so the panels go side by side: twice as wide, and no taller
  // (the legend below wraps into fewer rows).
  EXPECT_GT(two->width, one->width * 19 / 10);
  EXPECT_LE(two->height, one->height);
  EXPECT_GT(one->width, 400);
}

TEST_F(Render, PngAtAGivenMoment) {
  const fs::path file = out("at.png");
  const CliResult r = run_cli(render(runs_.single_id, file, "--at 2.5"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("t = 2.50 s (--at)"), std::string::npos) << r.out;
  EXPECT_TRUE(autocast::perception::read_image(file.string()).ok());
}

TEST_F(Render, Mp4HasOneFramePerDecisionInterval) {
  const fs::path file = out("run.mp4");
  const CliResult r = run_cli(render(runs_.single_id, file));
  ASSERT_EQ(r.code, 0) << r.out;
  auto info = autocast::perception::read_video_info(file.string());
  ASSERT_TRUE(info.ok()) << info.error().message;
  // One frame per 100 ms decision interval of the longer run: the first traffic step (20 ms), every
  // multiple of 100 ms, and the last step when the run stopped between two.
  const long long end_ms = std::llround(runs_.longest_sim_s * 1e3);
  const int expected = 1 + static_cast<int>(end_ms / 100) + (end_ms % 100 != 0 ? 1 : 0);
  EXPECT_EQ(info->frames, expected) << r.out;
  EXPECT_NE(r.out.find(std::to_string(info->frames) + " frames"), std::string::npos) << r.out;
  EXPECT_NEAR(info->fps, 10.0, 1e-6);
  EXPECT_EQ(info->width % 2, 0);
}

// A stored run the re-run does not reproduce (its closest distance edited) or that an older
// program version stored is refused, with nothing written.
TEST_F(Render, RefusesRunsThatDoNotMatchThisProgram) {
  using autocast::results::Store;
  auto src = Store::open(runs_.db.string(), Store::Mode::kExisting);
  ASSERT_TRUE(src.ok());
  auto rows = src->load_outcomes();
  ASSERT_TRUE(rows.ok());
  const auto row = std::find_if(rows->begin(), rows->end(), [](const auto& o) { return o.run.run_id == runs_.single_id; });
  ASSERT_NE(row, rows->end());

  const fs::path edited = autocast::test::fresh_temp_path("autocast_render_test", "edited.sqlite");
  {
    auto store = Store::open(edited.string());
    ASSERT_TRUE(store.ok());
    auto result = row->result;
    result.closest_distance_m += 0.5;
    ASSERT_TRUE(store->write_run(row->run, result).ok());
  }
  const fs::path file = out("edited.png");
  CliResult r = run_cli("render --db " + edited.string() + " --run " + runs_.single_id + " --out " + file.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("does not reproduce"), std::string::npos) << r.out;
  expect_nothing_written(file);

  const fs::path old = autocast::test::fresh_temp_path("autocast_render_test", "old.sqlite");
  {
    auto store = Store::open(old.string());
    ASSERT_TRUE(store.ok());
    auto run = row->run;
    run.program_version = "0.0.0-older";
    ASSERT_TRUE(store->write_run(run, row->result).ok());
  }
  r = run_cli("render --db " + old.string() + " --run " + runs_.single_id + " --out " + file.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("was stored by autocast 0.0.0-older"), std::string::npos) << r.out;
  expect_nothing_written(file);
}

// An interrupted MP4 render leaves nothing behind: SIGTERM or SIGINT while the video is being written
// removes its .partial file (it used to stay), and the process still ends by that signal.
TEST_F(Render, InterruptedMp4LeavesNoPartialFile) {
  for (const int sig : {SIGTERM, SIGINT}) {
    const fs::path file = out("interrupted.mp4");
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      signal(SIGINT, SIG_DFL);  // a background shell may have left it ignored
      if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) _exit(126);
      execl(AUTOCAST_BIN, AUTOCAST_BIN, "render", "--db", runs_.db.c_str(), "--run", runs_.single_id.c_str(), "--out",
            file.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    // Wait for the temporary to appear (the replay comes first), then interrupt.
    bool seen = false;
    int status = 0;
    while (!seen) {
      for (const auto& e : fs::directory_iterator(runs_.dir))
        if (e.path().filename().string().find("interrupted.partial") != std::string::npos) seen = true;
      if (!seen && waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we looked
      if (!seen) usleep(5000);
    }
    ASSERT_TRUE(seen) << "the render finished before its .partial file was seen";
    ASSERT_EQ(kill(pid, sig), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << ", status " << status;
    expect_nothing_written(file);
  }
}

struct BadRender {
  std::string what;
  std::string db;        // "" = the test's database
  std::string run;       // "" = the single run
  std::string out_name;
  std::string message_part;
};

class RenderRejects : public Render, public ::testing::WithParamInterface<BadRender> {};

TEST_P(RenderRejects, WithOneLineExitTwoAndNoFile) {
  const BadRender& c = GetParam();
  const fs::path file = out(c.out_name);
  const std::string db = c.db.empty() ? runs_.db.string() : c.db;
  const std::string run = c.run.empty() ? runs_.single_id : c.run;
  const CliResult r = run_cli("render --db " + db + " --run " + run + " --out " + file.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(c.message_part), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  expect_nothing_written(file);
}

INSTANTIATE_TEST_SUITE_P(Cases, RenderRejects, ::testing::Values(
    BadRender{"missing_db", "/nonexistent/runs.sqlite", "", "a.png", "/nonexistent/runs.sqlite"},
    BadRender{"unknown_run", "", "0123456789abcdef0123456789abcdef", "b.png", "0123456789abcdef0123456789abcdef"},
    BadRender{"extension", "", "", "c.gif", "unsupported extension '.gif'; expected .png or .mp4"}),
    [](const auto& info) { return info.param.what; });

TEST_F(Render, RejectsAMissingOutputDirectoryAndAMomentAfterTheEnd) {
  CliResult r = run_cli("render --db " + runs_.db.string() + " --run " + runs_.single_id + " --out /nonexistent/dir/x.png");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("folder '/nonexistent/dir' does not exist"), std::string::npos) << r.out;
  const fs::path file = out("late.png");
  r = run_cli(render(runs_.single_id, file, "--at 99"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--at 99"), std::string::npos) << r.out;
  expect_nothing_written(file);
}

}  // namespace
