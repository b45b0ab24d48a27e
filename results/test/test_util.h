// Shared helpers for the results tests: temporary store paths and sample runs.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "results/store.h"

namespace autocast::results::testing_util {

// A fresh path under the test temp dir; removes any leftovers (-wal, -shm) of an earlier run.
inline std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "autocast_results_tests" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(p + suffix);
  return p;
}

inline RunRecord sample_run(const std::string& id, const std::string& scenario = "red_light",
                            const std::string& mode = "single", const std::string& params = R"({"collider_speed_kmh": 20})") {
  RunRecord r;
  r.run_id = id;
  r.scenario = scenario;
  r.mode = mode;
  r.params_json = params;
  r.seed = 7;
  r.program_version = "0.1.0";
  r.build = "3f73eb4a1b2c";
  r.wall_s = 1.25;
  r.sim_s = 30.0;
  return r;
}

inline RunResult sample_result(Outcome o = Outcome::kSafe, double closest_m = 5.0) {
  RunResult r;
  r.outcome = o;
  r.closest_distance_m = closest_m;
  return r;
}

}  // namespace autocast::results::testing_util
