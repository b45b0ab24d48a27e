// runs.inputs_json (migration 10): each run keeps the files it read and their digests; stores written
// before it stay readable.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "results/store.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_run;
using testing_util::temp_path;

RunRecord with_inputs(const std::string& id) {
  RunRecord r = sample_run(id);
  r.inputs = {{"sumocfg", "/data/a/osm.sumocfg", "0123456789abcdef0123456789abcdef"},
              {"net", "/data/a/osm \"net\".net.xml", "fedcba9876543210fedcba9876543210"}};
  return r;
}

TEST(StoreInputs, RoundTripWithTheRun) {
  const std::string path = temp_path("inputs.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  ASSERT_TRUE(store->write_run(with_inputs("r1"), std::nullopt).ok());
  EXPECT_EQ(store->load_run("r1")->inputs, with_inputs("r1").inputs);
  ASSERT_TRUE(store->write_run(sample_run("r2"), std::nullopt).ok());
  EXPECT_TRUE(store->load_run("r2")->inputs.empty());
  auto all = store->list_runs();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ((*all)[0].inputs.size(), 2u);
}

// A store of schema 9 (before the column): read-only, its runs read with no inputs; opened for
// writing it gains the column and new runs keep theirs.
TEST(StoreInputs, VersionNineStoreStaysReadable) {
  const std::string path = temp_path("v9.sqlite");
  {
    auto store = Store::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->write_run(sample_run("old"), std::nullopt).ok());
  }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE runs DROP COLUMN inputs_json; DELETE FROM schema_version WHERE version >= 10; "
                               "PRAGMA journal_mode = DELETE;", nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  {
    auto ro = Store::open(path, Store::Mode::kReadOnly);
    ASSERT_TRUE(ro.ok()) << ro.error().message;
    EXPECT_EQ(*ro->schema_version(), 9);
    auto old = ro->load_run("old");
    ASSERT_TRUE(old.ok()) << old.error().message;
    EXPECT_TRUE(old->inputs.empty());
  }
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ(*store->schema_version(), Store::latest_schema_version());
  EXPECT_TRUE(store->load_run("old")->inputs.empty());
  ASSERT_TRUE(store->write_run(with_inputs("new"), std::nullopt).ok());
  EXPECT_EQ(store->load_run("new")->inputs, with_inputs("new").inputs);
}

}  // namespace
}  // namespace autocast::results
