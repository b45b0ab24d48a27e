// `autocast validate --quick` end to end (label slow: it runs every comparison, several minutes on a
// shared 2-core machine): exit 0 on a good build, every section present, no gating failure, and the
// report names the build that made it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;
using Result = autocast::test::CliResult;
Result run(const std::string& args) { return autocast::test::run_cli(args); }

// validate --quick: every comparison with published results at reduced sample sizes; exit 0 on a
// good build, and the report names the build it was made by.
TEST(Validate, QuickPassesAndNamesTheBuild) {
  // A folder (fresh_temp_path removes files only: a previous run's folder made it throw).
  const fs::path dir = fs::temp_directory_path() / "autocast_validate_test" / "out";
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  const Result r = run("validate --quick --jobs 2 --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.out;
  std::ifstream in(dir / "validation.md");
  ASSERT_TRUE(in.good()) << r.out;
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(std::regex_search(md, std::regex("- build: `([0-9a-f]{12}(-dirty)?|unknown)`"))) << md.substr(0, 400);
  EXPECT_NE(md.find("**--quick**"), std::string::npos);
  for (const char* section : {"## Path loss", "## 802.11p PDR", "## Schedulers", "## LiDAR", "## NHTSA", "## Surrogate safety"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  EXPECT_EQ(md.find("**FAIL**"), std::string::npos) << md;
  // Every NHTSA share carries its 95% Wilson interval, e.g. "| 0.0% [0.0, 43.4] |" (5 runs per cell).
  EXPECT_TRUE(std::regex_search(md, std::regex(R"(\| red_light \| single \| 5 \| [0-9.]+% \[[0-9.]+, [0-9.]+\] \|)"))) << md;
  EXPECT_NE(md.find("repetitions per configuration would bring every interval under +-5 points"), std::string::npos) << md;
}

}  // namespace
