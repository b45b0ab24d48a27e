// Fuzzes the scenario TOML loader: the input is a scenario file, loaded by path with
// scenarios::load_scenario (and resolved again, as a sweep does). The file sits in a temp directory
// beside a link to the built-in nets, so the scenarios' own `network = "../nets/..."` resolves.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "scenarios/scenario.h"
#include "tools/fuzz/fuzz_util.h"

namespace {

struct Dir {
  autocast::fuzz::TempDir tmp;
  std::filesystem::path file;
  Dir() {
    namespace fs = std::filesystem;
    fs::create_directories(tmp.path() / "scenario");
    fs::create_directory_symlink(fs::absolute(autocast::scenarios::scenario_dir() / "nets"), tmp.path() / "nets");
    file = tmp.path() / "scenario" / "scenario.toml";
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autocast::scenarios;
  static const Dir dir;
  autocast::fuzz::write_file(dir.file, data, size);
  auto sc = load_scenario(dir.file.string());
  if (!sc) return 0;
  (void)sc->params.to_json();
  for (const auto& a : sc->actors) (void)sc->find_vtype(a.vtype);
  (void)sc->resolve("fuzz");
  return 0;
}
