// Fuzzes opening a results database: the input is the file's bytes, opened with results::Store::open
// in kExisting mode (which may migrate it) and, from the same bytes again, in kReadOnly mode; each
// store that opens is read (list_runs, load_outcomes, and a few runs' series, schedules, deliveries).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "results/store.h"
#include "tools/fuzz/fuzz_util.h"

namespace {

void read_all(const autocast::results::Store& store) {
  (void)store.schema_version();
  (void)store.journal_mode();
  auto runs = store.list_runs();
  (void)store.load_outcomes();
  if (!runs) return;
  int n = 0;
  for (const auto& r : *runs) {
    if (++n > 4) break;
    (void)store.load_run(r.run_id);
    (void)store.load_series(r.run_id);
    (void)store.load_schedules(r.run_id);
    (void)store.load_deliveries(r.run_id);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using autocast::results::Store;
  static const autocast::fuzz::TempDir dir;
  const auto db = dir.path() / "fuzz.sqlite";
  for (Store::Mode mode : {Store::Mode::kExisting, Store::Mode::kReadOnly}) {
    for (const char* suffix : {"-wal", "-shm", "-journal"}) {
      std::error_code ec;
      std::filesystem::remove(db.string() + suffix, ec);
    }
    autocast::fuzz::write_file(db, data, size);
    auto store = Store::open(db.string(), mode);
    if (store) read_all(*store);
  }
  return 0;
}
