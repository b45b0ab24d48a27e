// The SQLite store: round trip, WAL, migrations applied once, atomic runs, merge, error messages.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "results/store.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_result;
using testing_util::sample_run;
using testing_util::temp_path;

// Counts rows with plain sqlite3, bypassing the Store, so the test sees exactly what is on disk.
long long count_rows(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  long long n = -1;
  if (sqlite3_step(s) == SQLITE_ROW) n = sqlite3_column_int64(s, 0);
  sqlite3_finalize(s);
  sqlite3_close(db);
  return n;
}

// Appends rather than `"w" + std::to_string(k)`, which trips GCC 12's -Wrestrict false positive at -O3.
std::string id_of(const char* prefix, int k) {
  std::string id = prefix;
  id += std::to_string(k);
  return id;
}

std::vector<SeriesRow> sample_series(double x0) {
  return {{0.0, "ego", x0, 1.0, 0.1, 10.0}, {0.0, "collider", 50.0, -1.0, kPi, 11.0}, {0.1, "ego", x0 + 1.0, 1.0, 0.1, 10.0}};
}

// A committed baseline (journal mode DELETE) opened by regress must stay byte for byte as it was.
TEST(Store, ReadOnlyOpenLeavesTheFileUntouched) {
  const std::string path = temp_path("ro.sqlite");
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE(store->write_run(sample_run("r1"), sample_result(Outcome::kSafe, 3.0)).ok());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA journal_mode = DELETE", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  const auto bytes = [&] {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string before = bytes();
  {
    auto store = Store::open(path, Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto runs = store->list_runs();
    ASSERT_TRUE(runs.ok());
    EXPECT_EQ(runs->size(), 1u);
    EXPECT_EQ(*store->journal_mode(), "delete");
  }
  EXPECT_EQ(bytes(), before);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
  EXPECT_FALSE(Store::open(temp_path("missing.sqlite"), Store::Mode::kReadOnly).ok());
}

// A sweep ends with a checkpoint: the file alone then holds every run, even with a second connection
// (another worker) still open, and the write-ahead log is empty.
TEST(Store, CheckpointFoldsTheLogIntoTheFile) {
  const std::string path = temp_path("ckpt.sqlite");
  auto writer = Store::open(path);
  ASSERT_TRUE(writer.ok()) << writer.error().message;
  auto other = Store::open(path);
  ASSERT_TRUE(other.ok());
  for (const char* id : {"c1", "c2", "c3"}) ASSERT_TRUE(writer->write_run(sample_run(id), sample_result(Outcome::kSafe, 3.0)).ok());
  ASSERT_GT(std::filesystem::file_size(path + "-wal"), 0u);
  ASSERT_TRUE(writer->checkpoint().ok());
  EXPECT_EQ(std::filesystem::file_size(path + "-wal"), 0u);
  const std::string copy = temp_path("ckpt_copy.sqlite");
  std::filesystem::copy_file(path, copy, std::filesystem::copy_options::overwrite_existing);
  auto read = Store::open(copy, Store::Mode::kReadOnly);
  ASSERT_TRUE(read.ok()) << read.error().message;
  auto runs = read->list_runs();
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ(runs->size(), 3u);
}

TEST(Store, RoundTrip) {
  const std::string path = temp_path("rt.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ(*store->journal_mode(), "wal");

  RunRecord run = sample_run("abc123");
  run.seed = 0xFFFFFFFFFFFFFFF0ull;  // above INT64_MAX: stored by bit pattern
  RunResult res = sample_result(Outcome::kNearMiss, 1.74);
  res.reaction_time_s = 7.2;
  res.aware_own_s = 12.5;
  res.aware_shared_s = 3.0;
  res.awareness_source = AwarenessSource::kShared;
  res.reward_ratio = 0.97;
  res.delivered_scheduled_ratio = 0.99;
  res.object_loss_rate = 0.05;
  res.scheduled_latency_ms = 42.0;
  res.staleness_ms = 80.0;
  const auto series = sample_series(0.0);
  const std::vector<ScheduleRow> schedules = {{0.1, 0, "truck", 3, {"ego", "rsu"}, 0.8}, {0.1, 1, "bg7", 1, {}, 0.0}};
  const std::vector<DeliveryRow> deliveries = {{0.12, "truck", "ego", 3, 4800, true, 20.0, 31.5, -2.25},
                                               {0.12, "truck", "rsu", 3, 4800, false, std::nullopt, {}, {}}};
  ASSERT_TRUE(store->write_run(run, res, series, schedules, deliveries).ok());

  RunRecord safe = sample_run("never-met");
  ASSERT_TRUE(store->write_run(safe, sample_result(Outcome::kSafe, std::numeric_limits<double>::infinity())).ok());

  auto runs = store->list_runs();
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->size(), 2u);
  run.created = 1;
  EXPECT_EQ((*runs)[0], run);
  EXPECT_EQ((*runs)[1].created, 2);

  auto outcomes = store->load_outcomes();
  ASSERT_TRUE(outcomes.ok());
  ASSERT_EQ(outcomes->size(), 2u);
  EXPECT_EQ((*outcomes)[0].result, res);
  EXPECT_TRUE(std::isinf((*outcomes)[1].result.closest_distance_m));
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM outcomes WHERE closest_distance_m IS NULL"), 1);

  EXPECT_EQ(*store->load_series("abc123"), series);
  EXPECT_EQ(*store->load_schedules("abc123"), schedules);
  EXPECT_EQ(*store->load_deliveries("abc123"), deliveries);
  EXPECT_TRUE(*store->has_run("abc123"));
  EXPECT_FALSE(*store->has_run("nope"));
  EXPECT_EQ(*store->load_run("abc123"), run);
}

TEST(Store, RewritingARunReplacesIt) {
  const std::string path = temp_path("replace.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->write_run(sample_run("r1"), sample_result(Outcome::kCrash, 0.0), sample_series(0.0)).ok());
  ASSERT_TRUE(store->write_run(sample_run("r1"), sample_result(Outcome::kSafe, 9.0), sample_series(5.0)).ok());
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM runs"), 1);
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM outcomes"), 1);
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM series"), 3);
  EXPECT_EQ(store->load_outcomes()->at(0).result.outcome, Outcome::kSafe);
  EXPECT_EQ(*store->load_series("r1"), sample_series(5.0));
}

TEST(Store, FailedRunHasNoOutcome) {
  const std::string path = temp_path("failed.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok());
  RunRecord bad = sample_run("f1");
  bad.status = RunStatus::kFailed;
  bad.error = "scenario 'x': unknown key 'foo'";
  ASSERT_TRUE(store->write_run(bad, std::nullopt).ok());
  ASSERT_EQ(store->list_runs()->size(), 1u);
  EXPECT_EQ(store->list_runs()->at(0).status, RunStatus::kFailed);
  EXPECT_EQ(store->list_runs()->at(0).error, bad.error);
  EXPECT_TRUE(store->load_outcomes()->empty());
}

TEST(Store, MigrationsAreAppliedOnce) {
  const std::string path = temp_path("migrate.sqlite");
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok());
    EXPECT_EQ(*store->schema_version(), Store::latest_schema_version());
    ASSERT_TRUE(store->write_run(sample_run("keep"), sample_result()).ok());
  }
  for (int k = 0; k < 2; ++k) {
    auto again = Store::open(path);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_EQ(*again->schema_version(), Store::latest_schema_version());
    EXPECT_TRUE(*again->has_run("keep"));
  }
  auto existing = Store::open(path, Store::Mode::kExisting);
  ASSERT_TRUE(existing.ok()) << existing.error().message;
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM schema_version"), Store::latest_schema_version());
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = 'runs'"), 1);
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'index' AND name = 'series_run'"), 1);
}

// A store written before migration 3 (no delivered_scheduled_ratio) gets the column on open and
// keeps its rows; the old runs read back with the figure empty.
TEST(Store, AwarenessAndExtrasRoundTripReplaceAndMerge) {
  const std::string path = temp_path("extras.sqlite"), out = temp_path("extras_merged.sqlite");
  RunResult r = sample_result();
  r.awareness_ratio = AwarenessRatio{100.0, 0.25, 0.75, 420};
  r.collective_perception = CollectivePerception{120, 30.5, 80, 42.5, 95.0, 140.0, 305, 0.125, 0.5, 3, 1,
                                                 {{0, 25, 40, 39}, {100, 125, 12, 7}},
                                                 {{0.1, 3, 2, 0.5, 0.75, 0.25, 4, 3}, {0.2, 3, 3, 0.5, 1.0, 0.0, 0, 0}}};
  const RunExtras extras{{"f.0", "f.3"}, {{"rsu_0", 1.5, -2.5}}, GeoReference{"+proj=utm +zone=32", -691184.23, -5335055.29}};
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE(store->write_run(sample_run("a"), r, {}, {}, {}, extras).ok());
    ASSERT_TRUE(store->write_run(sample_run("plain"), sample_result()).ok());
    const auto rows = store->load_outcomes();
    ASSERT_TRUE(rows.ok()) << rows.error().message;
    EXPECT_EQ(rows->at(0).result, r);
    EXPECT_FALSE(rows->at(1).result.awareness_ratio);
    EXPECT_EQ(*store->load_extras("a"), extras);
    EXPECT_EQ(*store->load_extras("plain"), RunExtras{});
    ASSERT_TRUE(store->write_run(sample_run("a"), r, {}, {}, {}, extras).ok());  // replaced, not doubled
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM equipped"), 2);
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM awareness"), 1);
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM collective_perception"), 1);
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM run_prr"), 2);
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM cp_series"), 2);
    EXPECT_FALSE(rows->at(1).result.collective_perception);
    EXPECT_FALSE(store->load_extras("nope"));
  }
  ASSERT_TRUE(Store::merge_into(out, {path}).ok());
  auto merged = Store::open(out, Store::Mode::kExisting);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged->load_extras("a"), extras);
  const auto rows = merged->load_outcomes();
  ASSERT_TRUE(rows.ok());
  EXPECT_EQ(rows->at(1).result.awareness_ratio, r.awareness_ratio);
  EXPECT_EQ(rows->at(1).result.collective_perception, r.collective_perception);
}

TEST(Store, VersionTwoStoreGainsTheDeliveredScheduledColumn) {
  const std::string path = temp_path("v2.sqlite");
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->write_run(sample_run("old"), sample_result()).ok());
  }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE outcomes DROP COLUMN delivered_scheduled_ratio; "
                               "ALTER TABLE runs DROP COLUMN inputs_json; ALTER TABLE runs DROP COLUMN build; ALTER TABLE outcomes DROP COLUMN fingerprint; DROP TABLE defense; DROP TABLE awareness; DROP TABLE equipped; DROP TABLE rsus; DROP TABLE geo; DROP TABLE collective_perception; DROP TABLE run_prr; DROP TABLE cp_series; ALTER TABLE deliveries DROP COLUMN x_m; ALTER TABLE deliveries DROP COLUMN y_m; "
                               "DELETE FROM schema_version WHERE version >= 3;", nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ(*store->schema_version(), Store::latest_schema_version());
  auto rows = store->load_outcomes();
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_FALSE((*rows)[0].result.delivered_scheduled_ratio);
  RunResult r = sample_result();
  r.delivered_scheduled_ratio = 0.5;
  ASSERT_TRUE(store->write_run(sample_run("new"), r).ok());
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM outcomes WHERE delivered_scheduled_ratio = 0.5"), 1);
}

// A store written before migration 4 (no runs.build): read-only it reads as it is, the runs' build
// empty; opened for writing it gains the column, the old runs keep "" and new runs store theirs.
TEST(Store, VersionThreeStoreReadsWithAnEmptyBuild) {
  const std::string path = temp_path("v3.sqlite");
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->write_run(sample_run("old"), sample_result()).ok());
  }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE runs DROP COLUMN inputs_json; ALTER TABLE runs DROP COLUMN build; ALTER TABLE outcomes DROP COLUMN fingerprint; DROP TABLE defense; DROP TABLE awareness; DROP TABLE equipped; DROP TABLE rsus; DROP TABLE geo; DROP TABLE collective_perception; DROP TABLE run_prr; DROP TABLE cp_series; ALTER TABLE deliveries DROP COLUMN x_m; ALTER TABLE deliveries DROP COLUMN y_m; "
                               "DELETE FROM schema_version WHERE version >= 4; "
                               "PRAGMA journal_mode = DELETE;", nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  {
    auto ro = Store::open(path, Store::Mode::kReadOnly);
    ASSERT_TRUE(ro.ok()) << ro.error().message;
    EXPECT_EQ(*ro->schema_version(), 3);
    auto runs = ro->list_runs();
    ASSERT_TRUE(runs.ok()) << runs.error().message;
    ASSERT_EQ(runs->size(), 1u);
    EXPECT_EQ((*runs)[0].build, "");
    EXPECT_EQ((*runs)[0].program_version, "0.1.0");
    auto rows = ro->load_outcomes();
    ASSERT_TRUE(rows.ok()) << rows.error().message;
    ASSERT_EQ(rows->size(), 1u);
    EXPECT_EQ((*rows)[0].run.build, "");
    EXPECT_EQ(ro->load_run("old")->build, "");
  }
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ(*store->schema_version(), Store::latest_schema_version());
  EXPECT_EQ(store->load_run("old")->build, "");
  ASSERT_TRUE(store->write_run(sample_run("new"), sample_result()).ok());
  EXPECT_EQ(store->load_run("new")->build, "3f73eb4a1b2c");
}

TEST(Store, AFailureMidwayLeavesNoRow) {
  const std::string path = temp_path("atomic.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE(store->write_run(sample_run("good"), sample_result(Outcome::kSafe, 4.0), sample_series(0.0)).ok());

  // The third series row carries NaN: runs and outcomes rows are already inserted when it fails.
  auto series = sample_series(0.0);
  series.push_back({0.2, "ego", std::nan(""), 1.0, 0.0, 10.0});
  auto st = store->write_run(sample_run("bad"), sample_result(Outcome::kCrash, 0.0), series);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find(path), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("series row 3"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("NOT NULL"), std::string::npos) << st.error().message;
  EXPECT_FALSE(*store->has_run("bad"));
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM outcomes WHERE run_id = 'bad'"), 0);
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM series WHERE run_id = 'bad'"), 0);

  // A failing rewrite of an existing run keeps the old copy whole.
  ASSERT_FALSE(store->write_run(sample_run("good"), sample_result(Outcome::kCrash, 0.0), series).ok());
  EXPECT_EQ(store->load_outcomes()->at(0).result.outcome, Outcome::kSafe);
  EXPECT_EQ(*store->load_series("good"), sample_series(0.0));

  // Bad params_json is rejected by the schema, with the file named.
  RunRecord bad_json = sample_run("json");
  bad_json.params_json = "{not json";
  auto st2 = store->write_run(bad_json, sample_result());
  ASSERT_FALSE(st2.ok());
  EXPECT_NE(st2.error().message.find(path), std::string::npos);
  EXPECT_FALSE(*store->has_run("json"));
  // The store still works afterwards.
  ASSERT_TRUE(store->write_run(sample_run("after"), sample_result()).ok());
  EXPECT_EQ(store->list_runs()->size(), 2u);
}

TEST(Store, TwoConnectionsShareOneFile) {
  // Sweep workers are processes with their own connection to the same file.
  const std::string path = temp_path("shared.sqlite");
  auto a = Store::open(path);
  auto b = Store::open(path);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int k = 0; k < 10; ++k) {
    Store& s = k % 2 ? *b : *a;
    ASSERT_TRUE(s.write_run(sample_run(id_of("w", k)), sample_result(), sample_series(k)).ok());
  }
  EXPECT_EQ(a->list_runs()->size(), 10u);
  EXPECT_EQ(b->list_runs()->size(), 10u);
  EXPECT_EQ(*a->load_series("w7"), sample_series(7));
}

TEST(Store, AKilledWriterLeavesOnlyWholeRuns) {
  // A child process writes runs with large series; the parent SIGKILLs it while it is writing.
  // Every run the file then holds must be complete: its outcome and all of its series rows.
  const std::string path = temp_path("killed.sqlite");
  constexpr int kRows = 20000;
  constexpr int kRunsBeforeKill = 3;
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    auto store = Store::open(path);
    if (!store.ok()) _exit(3);
    std::vector<SeriesRow> series;
    for (int i = 0; i < kRows; ++i) series.push_back({i * 0.02, "ego", 1.0 * i, 0.0, 0.0, 10.0});
    for (int k = 0;; ++k) {
      const char starting = 1;  // "about to write run k"
      if (k <= kRunsBeforeKill && write(fds[1], &starting, 1) != 1) _exit(5);
      if (!store->write_run(sample_run(id_of("k", k)), sample_result(), series).ok()) _exit(4);
    }
  }
  close(fds[1]);
  char c = 0;
  for (int k = 0; k <= kRunsBeforeKill; ++k) ASSERT_EQ(read(fds[0], &c, 1), 1);
  // Aim the kill into the middle of a write (one run takes ~100 ms here). The assertions below
  // hold wherever it lands; the pause only makes a broken writer likely to be caught.
  usleep(30 * 1000);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status));

  auto store = Store::open(path, Store::Mode::kExisting);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto runs = store->list_runs();
  ASSERT_TRUE(runs.ok());
  EXPECT_GE(runs->size(), static_cast<std::size_t>(kRunsBeforeKill));
  EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM outcomes"), static_cast<long long>(runs->size()));
  for (const auto& r : *runs)
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM series WHERE run_id = '" + r.run_id + "'"), kRows) << r.run_id;
  EXPECT_EQ(count_rows(path, "SELECT COUNT(DISTINCT run_id) FROM series"), static_cast<long long>(runs->size()));
}

TEST(Store, MergeHasNoDuplicates) {
  const std::string a = temp_path("shard_a.sqlite");
  const std::string b = temp_path("shard_b.sqlite");
  const std::string out = temp_path("merged.sqlite");
  {
    auto sa = Store::open(a);
    ASSERT_TRUE(sa.ok());
    ASSERT_TRUE(sa->write_run(sample_run("A"), sample_result(), sample_series(0.0)).ok());
    ASSERT_TRUE(sa->write_run(sample_run("B"), sample_result(Outcome::kNearMiss, 1.0), sample_series(2.0)).ok());
    auto sb = Store::open(b);
    ASSERT_TRUE(sb.ok());
    // B again, the same outcome (another worker's copy): one run, the first input's.
    RunRecord again = sample_run("B");
    again.wall_s = 9.0;
    ASSERT_TRUE(sb->write_run(again, sample_result(Outcome::kNearMiss, 1.0), sample_series(2.0),
                              {{0.1, 0, "truck", 1, {"ego"}, 1.0}}, {{0.1, "truck", "ego", 1, 240, true, 5.0, {}, {}}}).ok());
    ASSERT_TRUE(sb->write_run(sample_run("C"), sample_result(), sample_series(3.0)).ok());
  }
  auto stats = Store::merge_into(out, {a, b, a});  // an input listed twice changes nothing
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_EQ(stats->inputs, 3);
  EXPECT_EQ(stats->runs_read, 6);
  EXPECT_EQ(stats->runs_written, 3);
  EXPECT_EQ(stats->duplicates, 3);
  EXPECT_EQ(count_rows(out, "SELECT COUNT(*) FROM runs"), 3);
  EXPECT_EQ(count_rows(out, "SELECT COUNT(*) FROM outcomes"), 3);
  EXPECT_EQ(count_rows(out, "SELECT COUNT(*) FROM series"), 9);
  EXPECT_EQ(count_rows(out, "SELECT COUNT(*) FROM schedules"), 0);  // B's kept copy is a's
  auto merged = Store::open(out, Store::Mode::kReadOnly);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged->load_series("B"), sample_series(2.0));
  EXPECT_EQ(merged->load_run("B")->wall_s, 1.25);
  auto outcomes = merged->load_outcomes();
  ASSERT_TRUE(outcomes.ok());
  ASSERT_EQ(outcomes->size(), 3u);
  std::vector<std::string> ids;
  for (const auto& o : *outcomes) ids.push_back(o.run.run_id);
  EXPECT_EQ(ids, (std::vector<std::string>{"A", "B", "C"}));  // insertion order kept
  EXPECT_EQ(outcomes->at(0).run.build, "3f73eb4a1b2c");  // the build travels with its run
  // The output must be new: merging again into it is refused and leaves it as it was.
  auto again = Store::merge_into(out, {a, b});
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("already exists"), std::string::npos) << again.error().message;
  EXPECT_EQ(count_rows(out, "SELECT COUNT(*) FROM runs"), 3);
}

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Two shards hold the same run: one failed (a worker died), one ok. The ok copy is kept whichever
// shard comes first; before, the later input's copy won and an outcome could vanish.
TEST(Store, MergeKeepsTheOkCopyWhateverTheOrder) {
  const std::string ok = temp_path("ok.sqlite"), failed = temp_path("failed.sqlite");
  {
    auto s = Store::open(ok);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE(s->write_run(sample_run("X"), sample_result(Outcome::kCrash, 0.0), sample_series(1.0)).ok());
    auto f = Store::open(failed);
    ASSERT_TRUE(f.ok());
    RunRecord bad = sample_run("X");
    bad.status = RunStatus::kFailed;
    bad.error = "worker died";
    ASSERT_TRUE(f->write_run(bad, std::nullopt).ok());
    RunRecord only_failed = sample_run("Y");
    only_failed.status = RunStatus::kFailed;
    only_failed.error = "timeout";
    ASSERT_TRUE(f->write_run(only_failed, std::nullopt).ok());
  }
  for (const auto& inputs : {std::vector<std::string>{ok, failed}, std::vector<std::string>{failed, ok}}) {
    const std::string out = temp_path(inputs[0] == ok ? "ok_first.sqlite" : "failed_first.sqlite");
    auto stats = Store::merge_into(out, inputs);
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    EXPECT_EQ(stats->runs_written, 2);
    EXPECT_EQ(stats->failed_replaced, 1);
    auto m = Store::open(out, Store::Mode::kReadOnly);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->load_run("X")->status, RunStatus::kOk) << out;
    EXPECT_EQ(m->load_run("Y")->status, RunStatus::kFailed) << out;  // a run only failed stays failed
    const auto rows = m->load_outcomes();
    ASSERT_TRUE(rows.ok());
    ASSERT_EQ(rows->size(), 1u) << out;
    EXPECT_EQ(rows->at(0).result.outcome, Outcome::kCrash);
    EXPECT_EQ(*m->load_series("X"), sample_series(1.0));
  }
}

// Two ok copies of one run id with different outcomes cannot both be right: an error naming both
// inputs, and no output. Runs of two builds are refused unless allowed.
TEST(Store, MergeRefusesConflictingOkCopiesAndMixedBuilds) {
  const std::string a = temp_path("a.sqlite"), b = temp_path("b.sqlite"), c = temp_path("c.sqlite");
  {
    auto sa = Store::open(a);
    ASSERT_TRUE(sa.ok());
    ASSERT_TRUE(sa->write_run(sample_run("R"), sample_result(Outcome::kSafe, 4.0)).ok());
    auto sb = Store::open(b);
    ASSERT_TRUE(sb.ok());
    ASSERT_TRUE(sb->write_run(sample_run("R"), sample_result(Outcome::kCrash, 0.0)).ok());
    auto sc = Store::open(c);
    ASSERT_TRUE(sc.ok());
    RunRecord other = sample_run("S");
    other.build = "0123456789ab-dirty";
    ASSERT_TRUE(sc->write_run(other, sample_result()).ok());
  }
  const std::string out = temp_path("out.sqlite");
  auto conflict = Store::merge_into(out, {a, b});
  ASSERT_FALSE(conflict.ok());
  const std::string& m = conflict.error().message;
  EXPECT_NE(m.find("run R"), std::string::npos) << m;
  EXPECT_NE(m.find("'" + a + "'"), std::string::npos) << m;
  EXPECT_NE(m.find("'" + b + "'"), std::string::npos) << m;
  EXPECT_NE(m.find("safe"), std::string::npos) << m;
  EXPECT_NE(m.find("crash"), std::string::npos) << m;
  EXPECT_FALSE(std::filesystem::exists(out));

  auto mixed = Store::merge_into(out, {a, c});
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().message.find("2 builds"), std::string::npos) << mixed.error().message;
  EXPECT_NE(mixed.error().message.find("0123456789ab-dirty (" + c + ")"), std::string::npos) << mixed.error().message;
  EXPECT_NE(mixed.error().message.find("--allow-mixed-builds"), std::string::npos) << mixed.error().message;
  EXPECT_FALSE(std::filesystem::exists(out));
  auto allowed = Store::merge_into(out, {a, c}, MergeOptions{true});
  ASSERT_TRUE(allowed.ok()) << allowed.error().message;
  EXPECT_EQ(allowed->runs_written, 2);
}

// Readers never write: a merge's inputs and a read-only open keep their bytes and get no -wal/-shm
// beside them, even when the file is chmod 444 (SQLite's WAL reader used to create both).
TEST(Store, ReadersLeaveNoSideFiles) {
  const std::string in = temp_path("in.sqlite");
  {
    auto s = Store::open(in);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE(s->write_run(sample_run("R"), sample_result(), sample_series(0.0)).ok());
  }
  ASSERT_FALSE(std::filesystem::exists(in + "-wal"));  // the last connection folded its log in
  std::filesystem::permissions(in, std::filesystem::perms::owner_read | std::filesystem::perms::group_read |
                                       std::filesystem::perms::others_read);
  const std::string before = file_bytes(in);
  {
    auto ro = Store::open(in, Store::Mode::kReadOnly);
    ASSERT_TRUE(ro.ok()) << ro.error().message;
    EXPECT_EQ(ro->list_runs()->size(), 1u);
    EXPECT_EQ(*ro->load_series("R"), sample_series(0.0));
    EXPECT_FALSE(std::filesystem::exists(in + "-wal"));
    EXPECT_FALSE(std::filesystem::exists(in + "-shm"));
  }
  ASSERT_TRUE(Store::merge_into(temp_path("merged.sqlite"), {in}).ok());
  EXPECT_EQ(file_bytes(in), before);
  EXPECT_FALSE(std::filesystem::exists(in + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(in + "-shm"));
}

// A sweep still writing keeps its newest runs in the -wal: a reader sees them too.
TEST(Store, ReadOnlyOpenReadsRunsStillInTheLog) {
  const std::string path = temp_path("live.sqlite");
  auto writer = Store::open(path);
  ASSERT_TRUE(writer.ok());
  for (const char* id : {"w1", "w2"}) ASSERT_TRUE(writer->write_run(sample_run(id), sample_result()).ok());
  ASSERT_GT(std::filesystem::file_size(path + "-wal"), 0u);
  auto ro = Store::open(path, Store::Mode::kReadOnly);
  ASSERT_TRUE(ro.ok()) << ro.error().message;
  EXPECT_EQ(ro->list_runs()->size(), 2u);
}

// A results folder shared read-only (an archive, another user's sweep on a cluster) reads: a child
// process without write permission there (as root: user nobody) opens and lists the store.
TEST(Store, ReadOnlyOpenReadsInAReadOnlyFolder) {
  namespace fs = std::filesystem;
  const std::string path = temp_path("shared/ro.sqlite");
  fs::create_directories(fs::path(path).parent_path());
  {
    auto s = Store::open(path);
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_TRUE(s->write_run(sample_run("R"), sample_result()).ok());
  }
  ASSERT_FALSE(fs::exists(path + "-wal"));
  const fs::path dir = fs::path(path).parent_path();
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(path, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    auto store = Store::open(path, Store::Mode::kReadOnly);
    std::string msg = store.ok() ? std::to_string(store->list_runs().ok() ? store->list_runs()->size() : 99)
                                 : store.error().message;
    if (write(fds[1], msg.data(), msg.size()) < 0) _exit(4);
    _exit(store.ok() ? 0 : 1);
  }
  close(fds[1]);
  std::string msg;
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) msg.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << msg;
  EXPECT_EQ(msg, "1");
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_FALSE(fs::exists(path + "-shm"));
}

// Creating a store where that cannot be done names the folder and why.
TEST(Store, CreatingInAMissingFolderNamesIt) {
  auto r = Store::open("/nonexistent/dir/x.sqlite");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("folder '/nonexistent/dir' does not exist"), std::string::npos) << r.error().message;
}

// A file that is not SQLite says so, instead of "cannot read the schema: file is not a database".
TEST(Store, ANonDatabaseFileIsNamedAsSuch) {
  const std::string text = temp_path("notes.geojson");
  std::ofstream(text) << "{\"type\": \"FeatureCollection\", \"features\": []} and some more text to pass 100 bytes ......\n";
  auto r = Store::open(text, Store::Mode::kReadOnly);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'" + text + "' is not an SQLite database"), std::string::npos) << r.error().message;
}

TEST(Store, DefenseCountsRoundTripReplaceAndMerge) {
  const std::string path = temp_path("defense.sqlite"), out = temp_path("defense_merged.sqlite");
  RunResult guarded = sample_result();
  guarded.defense = DefenseCounts{40, 38, 120, 3};
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE(store->write_run(sample_run("g"), guarded).ok());
    ASSERT_TRUE(store->write_run(sample_run("plain"), sample_result()).ok());
    const auto rows = store->load_outcomes();
    ASSERT_TRUE(rows.ok()) << rows.error().message;
    EXPECT_EQ(rows->at(0).result, guarded);
    EXPECT_FALSE(rows->at(1).result.defense.has_value());
    RunResult again = guarded;
    again.defense = DefenseCounts{1, 0, 2, 0};
    ASSERT_TRUE(store->write_run(sample_run("g"), again).ok());  // a rewritten run replaces its counts
    EXPECT_EQ(count_rows(path, "SELECT COUNT(*) FROM defense"), 1);
    EXPECT_EQ(count_rows(path, "SELECT malicious FROM defense WHERE run_id = 'g'"), 1);
    ASSERT_TRUE(store->write_run(sample_run("g"), guarded).ok());
  }
  ASSERT_TRUE(Store::merge_into(out, {path}).ok());
  auto merged = Store::open(out, Store::Mode::kExisting);
  ASSERT_TRUE(merged.ok());
  const auto rows = merged->load_outcomes();
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ(rows->at(0).run.run_id, "plain");  // "g" was rewritten last
  EXPECT_FALSE(rows->at(0).result.defense.has_value());
  EXPECT_EQ(rows->at(1).result.defense, guarded.defense);
  EXPECT_EQ(count_rows(out, "SELECT honest_rejected FROM defense WHERE run_id = 'g'"), 3);
}

TEST(Store, MissingAndForeignFilesGiveErrorsNamingThem) {
  const std::string missing = temp_path("missing.sqlite");
  auto r = Store::open(missing, Store::Mode::kExisting);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(missing), std::string::npos);
  EXPECT_NE(r.error().message.find("does not exist"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));  // reading never creates

  const std::string out = temp_path("out.sqlite");
  auto m = Store::merge_into(out, {missing});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find(missing), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing written

  const std::string text = temp_path("notes.sqlite");
  std::ofstream(text) << "these are not the results you are looking for, not a database at all, no\n";
  auto t = Store::open(text, Store::Mode::kExisting);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find(text), std::string::npos) << t.error().message;

  const std::string foreign = temp_path("foreign.sqlite");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE t (x)", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  auto f = Store::open(foreign, Store::Mode::kExisting);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("not an autocast results store"), std::string::npos) << f.error().message;

  auto ok = Store::open(temp_path("s.sqlite"));
  ASSERT_TRUE(ok.ok());
  auto series = ok->load_series("deadbeef");
  ASSERT_FALSE(series.ok());
  EXPECT_NE(series.error().message.find("'deadbeef'"), std::string::npos);
  EXPECT_NE(series.error().message.find(ok->path()), std::string::npos);
  auto run = ok->load_run("deadbeef");
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find("'deadbeef'"), std::string::npos);
}

}  // namespace
}  // namespace autocast::results
