#include "results/store.h"

#include <sqlite3.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

namespace autocast::results {
namespace {

// Ordered migrations; migration k brings a store from version k-1 to k. Never edit a shipped
// migration: add a new one.
struct Migration {
  int version;
  const char* description;
  const char* sql;
};

constexpr Migration kMigrations[] = {
    {1, "runs, outcomes, series, schedules, deliveries", R"sql(
CREATE TABLE runs (
  run_id TEXT PRIMARY KEY NOT NULL,
  scenario TEXT NOT NULL,
  mode TEXT NOT NULL,
  params_json TEXT NOT NULL CHECK (json_valid(params_json)),
  seed INTEGER NOT NULL,
  program_version TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
  error TEXT NOT NULL,
  wall_s REAL NOT NULL,
  sim_s REAL NOT NULL,
  created INTEGER NOT NULL
);
CREATE TABLE outcomes (
  run_id TEXT PRIMARY KEY NOT NULL,
  outcome TEXT NOT NULL CHECK (outcome IN ('safe', 'near_miss', 'deadlock', 'crash')),
  closest_distance_m REAL,
  crash_time_s REAL,
  reaction_time_s REAL,
  aware_own_s REAL,
  aware_shared_s REAL,
  awareness_source TEXT CHECK (awareness_source IS NULL OR awareness_source IN ('own', 'shared')),
  reward_ratio REAL,
  object_loss_rate REAL,
  scheduled_latency_ms REAL,
  staleness_ms REAL
);
CREATE TABLE series (
  run_id TEXT NOT NULL,
  t_s REAL NOT NULL,
  actor TEXT NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  heading_rad REAL NOT NULL,
  speed_mps REAL NOT NULL
);
CREATE TABLE schedules (
  run_id TEXT NOT NULL,
  t_s REAL NOT NULL,
  frame INTEGER NOT NULL,
  sender TEXT NOT NULL,
  object INTEGER NOT NULL,
  receivers TEXT NOT NULL CHECK (json_valid(receivers)),
  reward REAL NOT NULL
);
CREATE TABLE deliveries (
  run_id TEXT NOT NULL,
  t_s REAL NOT NULL,
  sender TEXT NOT NULL,
  receiver TEXT NOT NULL,
  object INTEGER NOT NULL,
  bytes INTEGER NOT NULL,
  delivered INTEGER NOT NULL CHECK (delivered IN (0, 1)),
  latency_ms REAL
);
)sql"},
    {2, "per-run indexes on the child tables", R"sql(
CREATE INDEX series_run ON series (run_id);
CREATE INDEX schedules_run ON schedules (run_id);
CREATE INDEX deliveries_run ON deliveries (run_id);
CREATE INDEX runs_created ON runs (created);
)sql"},
    {3, "outcomes.delivered_scheduled_ratio: delivered / scheduled reward (reward_ratio is delivered / requested)", R"sql(
ALTER TABLE outcomes ADD COLUMN delivered_scheduled_ratio REAL;
)sql"},
    {4, "runs.build: the source the program was built from ('' for runs stored before)", R"sql(
ALTER TABLE runs ADD COLUMN build TEXT NOT NULL DEFAULT '';
)sql"},
    {5, "outcomes.fingerprint: hash of the run's trajectories and deliveries ('' for runs stored before)", R"sql(
ALTER TABLE outcomes ADD COLUMN fingerprint TEXT NOT NULL DEFAULT '';
)sql"},
    {6, "outcome 'incomplete'; surrogate safety measures min_ttc_s, pet_s, max_drac_mps2, closest_in_conflict_m "
        "(NULL: none, or stored before)", R"sql(
CREATE TABLE outcomes_v6 (
  run_id TEXT PRIMARY KEY NOT NULL,
  outcome TEXT NOT NULL CHECK (outcome IN ('safe', 'incomplete', 'near_miss', 'deadlock', 'crash')),
  closest_distance_m REAL,
  crash_time_s REAL,
  reaction_time_s REAL,
  aware_own_s REAL,
  aware_shared_s REAL,
  awareness_source TEXT CHECK (awareness_source IS NULL OR awareness_source IN ('own', 'shared')),
  reward_ratio REAL,
  object_loss_rate REAL,
  scheduled_latency_ms REAL,
  staleness_ms REAL,
  delivered_scheduled_ratio REAL,
  fingerprint TEXT NOT NULL DEFAULT '',
  min_ttc_s REAL,
  pet_s REAL,
  max_drac_mps2 REAL,
  closest_in_conflict_m REAL
);
INSERT INTO outcomes_v6 (run_id, outcome, closest_distance_m, crash_time_s, reaction_time_s, aware_own_s,
  aware_shared_s, awareness_source, reward_ratio, object_loss_rate, scheduled_latency_ms, staleness_ms,
  delivered_scheduled_ratio, fingerprint)
SELECT run_id, outcome, closest_distance_m, crash_time_s, reaction_time_s, aware_own_s, aware_shared_s,
  awareness_source, reward_ratio, object_loss_rate, scheduled_latency_ms, staleness_ms,
  delivered_scheduled_ratio, fingerprint FROM outcomes;
DROP TABLE outcomes;
ALTER TABLE outcomes_v6 RENAME TO outcomes;
)sql"},
    {7, "defense: the plausibility defence's decisions per run (runs with defense.plausibility only)", R"sql(
CREATE TABLE defense (
  run_id TEXT PRIMARY KEY NOT NULL,
  malicious INTEGER NOT NULL,
  malicious_rejected INTEGER NOT NULL,
  honest INTEGER NOT NULL,
  honest_rejected INTEGER NOT NULL
);
)sql"},
    {8, "awareness (environmental awareness ratio), equipped vehicles, RSUs and the network's geo reference per run", R"sql(
CREATE TABLE awareness (
  run_id TEXT PRIMARY KEY NOT NULL,
  radius_m REAL NOT NULL,
  own REAL NOT NULL,
  combined REAL NOT NULL,
  samples INTEGER NOT NULL
);
CREATE TABLE equipped (
  run_id TEXT NOT NULL,
  vehicle TEXT NOT NULL
);
CREATE TABLE rsus (
  run_id TEXT NOT NULL,
  rsu TEXT NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL
);
CREATE TABLE geo (
  run_id TEXT PRIMARY KEY NOT NULL,
  proj TEXT NOT NULL,
  offset_x_m REAL NOT NULL,
  offset_y_m REAL NOT NULL
);
CREATE INDEX equipped_run ON equipped (run_id);
CREATE INDEX rsus_run ON rsus (run_id);
)sql"},
    {9, "collective-perception figures per run (age of information, channel busy ratio, objects per vehicle-second, TTC conflicts between equipped vehicles) and PRR vs distance", R"sql(
CREATE TABLE collective_perception (
  run_id TEXT PRIMARY KEY NOT NULL,
  objects_sent INTEGER NOT NULL,
  vehicle_seconds REAL NOT NULL,
  aoi_samples INTEGER NOT NULL,
  aoi_mean_ms REAL NOT NULL,
  aoi_p95_ms REAL NOT NULL,
  aoi_max_ms REAL NOT NULL,
  cbr_samples INTEGER NOT NULL,
  cbr_mean REAL NOT NULL,
  cbr_max REAL NOT NULL,
  conflicts INTEGER NOT NULL,
  contacts INTEGER NOT NULL
);
CREATE TABLE run_prr (
  run_id TEXT NOT NULL,
  distance_lo_m REAL NOT NULL,
  distance_hi_m REAL NOT NULL,
  intended INTEGER NOT NULL,
  received INTEGER NOT NULL
);
CREATE INDEX run_prr_run ON run_prr (run_id);
CREATE TABLE cp_series (
  run_id TEXT NOT NULL,
  t_s REAL NOT NULL,
  equipped INTEGER NOT NULL,
  awareness_samples INTEGER NOT NULL,
  awareness_own REAL NOT NULL,
  awareness_combined REAL NOT NULL,
  cbr_mean REAL NOT NULL,
  objects_sent INTEGER NOT NULL,
  objects_delivered INTEGER NOT NULL
);
CREATE INDEX cp_series_run ON cp_series (run_id);
ALTER TABLE deliveries ADD COLUMN x_m REAL;
ALTER TABLE deliveries ADD COLUMN y_m REAL;
)sql"},
    {10, "runs.inputs_json: the files a run read and their content digests", R"sql(
ALTER TABLE runs ADD COLUMN inputs_json TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(inputs_json));
)sql"},
    {11, "cpm: the ETSI collective perception messages of a run (mode cpm)", R"sql(
CREATE TABLE IF NOT EXISTS cpm (
  run_id TEXT PRIMARY KEY NOT NULL REFERENCES runs(run_id),
  messages INTEGER NOT NULL,
  segments INTEGER NOT NULL,
  objects INTEGER NOT NULL,
  bytes INTEGER NOT NULL,
  with_sensor_info INTEGER NOT NULL,
  vehicle_seconds REAL NOT NULL,
  objects_histogram TEXT NOT NULL CHECK (json_valid(objects_histogram))
);
)sql"},
};

// The oldest schema a read-only store may have: reading one without runs.build is supported.
constexpr int kOldestReadOnlyVersion = 3;

Error sql_error(const std::string& path, sqlite3* db, const std::string& what) {
  if (!db) return Error{"results database '" + path + "': " + what + ": out of memory"};
  const int rc = sqlite3_extended_errcode(db);
  if ((rc & 0xff) == SQLITE_NOTADB) return Error{"results database '" + path + "' is not an SQLite database (" + what + ")"};
  std::string why = sqlite3_errmsg(db);
  // "unable to open database file" alone does not say whether the file, its folder or a -shm is at fault.
  if (const int e = sqlite3_system_errno(db); e != 0 && ((rc & 0xff) == SQLITE_CANTOPEN || (rc & 0xff) == SQLITE_IOERR))
    why += std::string(" (") + std::strerror(e) + ")";
  return Error{"results database '" + path + "': " + what + ": " + why};
}

// A path as an SQLite URI (https://sqlite.org/uri.html): absolute, every byte that is not plainly safe
// percent-encoded, so '?', '#' and '%' in a file name stay part of it.
std::string file_uri(const std::string& path, const std::string& query) {
  std::error_code ec;
  std::string abs = std::filesystem::absolute(path, ec).lexically_normal().string();
  if (ec) abs = path;
  std::string uri = "file://";
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (const unsigned char c : abs) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '_' || c == '-' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 15];
    }
  }
  return query.empty() ? uri : uri + "?" + query;
}

// How a reader opens `path` without writing anything beside it. A WAL database whose log is absent or
// empty is complete in its file: opened immutable (SQLite then takes no locks and never creates -wal
// or -shm, so a read-only folder or a chmod 444 file reads as it is). A non-empty -wal holds runs
// not yet in the file (a sweep still writing, or one killed): it is read with mode=ro, which needs
// a -shm there or a writable folder to create it. (A writer that opens the file after this check
// writes into its own -wal; the file itself changes only when that writer checkpoints.)
struct ReadOnlyUri {
  std::string uri;
  bool has_log = false;
};
ReadOnlyUri read_only_uri(const std::string& path) {
  std::error_code ec;
  const auto wal_size = std::filesystem::file_size(path + "-wal", ec);
  const bool has_log = !ec && wal_size > 0;
  return {file_uri(path, has_log ? "mode=ro" : "immutable=1"), has_log};
}

// A prepared statement; finalized on scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) { rc_ = sqlite3_prepare_v2(db, sql, -1, &s_, nullptr); }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  bool ok() const { return rc_ == SQLITE_OK || rc_ == SQLITE_ROW || rc_ == SQLITE_DONE; }
  void bind(int i, const std::string& v) {
    if (ok()) rc_ = sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void bind(int i, std::int64_t v) { if (ok()) rc_ = sqlite3_bind_int64(s_, i, v); }
  // NaN binds as NULL in SQLite, which a NOT NULL column then rejects: bad numbers never get in.
  void bind(int i, double v) { if (ok()) rc_ = sqlite3_bind_double(s_, i, v); }
  void bind(int i, const std::optional<double>& v) {
    if (!ok()) return;
    rc_ = v ? sqlite3_bind_double(s_, i, *v) : sqlite3_bind_null(s_, i);
  }
  void bind_null(int i) { if (ok()) rc_ = sqlite3_bind_null(s_, i); }
  // Returns true while rows come; check ok() afterwards.
  bool step() {
    if (!ok()) return false;
    rc_ = sqlite3_step(s_);
    return rc_ == SQLITE_ROW;
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
    rc_ = SQLITE_OK;
  }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(s_, c);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }
  std::int64_t int64(int c) const { return sqlite3_column_int64(s_, c); }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  bool is_null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  std::optional<double> opt_real(int c) const { return is_null(c) ? std::nullopt : std::optional<double>(real(c)); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  int rc_ = SQLITE_OK;
};

Status exec(const std::string& path, sqlite3* db, const char* sql, const std::string& what) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    Error e{"results database '" + path + "': " + what + ": " + (msg ? msg : sqlite3_errmsg(db))};
    sqlite3_free(msg);
    return e;
  }
  return ok_status();
}

// Rolls back unless commit() succeeded: every early return of a writer leaves the file untouched.
class Transaction {
 public:
  Transaction(const std::string& path, sqlite3* db) : path_(path), db_(db) {}
  ~Transaction() {
    if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Status begin() {
    auto s = exec(path_, db_, "BEGIN IMMEDIATE", "cannot start a transaction");
    open_ = s.ok();
    return s;
  }
  Status commit() {
    auto s = exec(path_, db_, "COMMIT", "cannot commit");
    if (s.ok()) open_ = false;
    return s;
  }

 private:
  const std::string& path_;
  sqlite3* db_;
  bool open_ = false;
};

Expected<bool> table_exists(const std::string& path, sqlite3* db, const char* table) {
  Stmt s(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1");
  s.bind(1, std::string(table));
  const bool found = s.step();
  if (!s.ok()) return sql_error(path, db, "cannot read the schema");
  return found;
}

Expected<int> read_version(const std::string& path, sqlite3* db) {
  Stmt s(db, "SELECT COALESCE(MAX(version), 0) FROM schema_version");
  if (!s.step()) return sql_error(path, db, "cannot read schema_version");
  return static_cast<int>(s.int64(0));
}

Status migrate(const std::string& path, sqlite3* db) {
  Transaction tx(path, db);
  AC_TRY(tx.begin());
  AC_TRY(exec(path, db,
              "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY NOT NULL, "
              "description TEXT NOT NULL)",
              "cannot create schema_version"));
  AC_ASSIGN_OR_RETURN(const int current, read_version(path, db));
  if (current > Store::latest_schema_version())
    return Error{"results database '" + path + "' has schema version " + std::to_string(current) +
                 ", newer than this program's " + std::to_string(Store::latest_schema_version()) +
                 ": use a newer autocast"};
  for (const Migration& m : kMigrations) {
    if (m.version <= current) continue;
    AC_TRY(exec(path, db, m.sql, "migration " + std::to_string(m.version) + " failed"));
    Stmt ins(db, "INSERT INTO schema_version (version, description) VALUES (?1, ?2)");
    ins.bind(1, static_cast<std::int64_t>(m.version));
    ins.bind(2, std::string(m.description));
    ins.step();
    if (!ins.ok()) return sql_error(path, db, "cannot record migration " + std::to_string(m.version));
  }
  return tx.commit();
}

std::optional<double> finite_or_null(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

// The columns read_run reads, in its order; a store without runs.build reads '' in its place.
std::string run_columns(bool has_build, bool has_inputs) {
  return std::string("r.run_id, r.scenario, r.mode, r.params_json, r.seed, r.program_version, r.status, r.error, "
                     "r.wall_s, r.sim_s, r.created, ") +
         (has_build ? "r.build" : "''") + (has_inputs ? ", r.inputs_json" : ", '[]'");
}
constexpr int kRunColumnCount = 13;

std::string inputs_to_json(const std::vector<InputFile>& inputs) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& f : inputs) j.push_back({{"role", f.role}, {"path", f.path}, {"digest", f.digest}});
  return j.dump();
}

std::vector<InputFile> inputs_from_json(const std::string& text) {
  std::vector<InputFile> out;
  const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_array()) return out;
  for (const auto& f : j)
    if (f.is_object())
      out.push_back({f.value("role", std::string()), f.value("path", std::string()), f.value("digest", std::string())});
  return out;
}

Expected<RunRecord> read_run(const std::string& path, const Stmt& s, sqlite3* db) {
  RunRecord r;
  r.run_id = s.text(0);
  r.scenario = s.text(1);
  r.mode = s.text(2);
  r.params_json = s.text(3);
  r.seed = static_cast<std::uint64_t>(s.int64(4));
  r.program_version = s.text(5);
  const std::string status = s.text(6);
  if (status == "ok") {
    r.status = RunStatus::kOk;
  } else if (status == "failed") {
    r.status = RunStatus::kFailed;
  } else {
    return sql_error(path, db, "run '" + r.run_id + "' has status '" + status + "', expected ok or failed");
  }
  r.error = s.text(7);
  r.wall_s = s.real(8);
  r.sim_s = s.real(9);
  r.created = s.int64(10);
  r.build = s.text(11);
  r.inputs = inputs_from_json(s.text(12));
  return r;
}

}  // namespace

const char* run_status_name(RunStatus s) { return s == RunStatus::kOk ? "ok" : "failed"; }

int Store::latest_schema_version() { return kMigrations[std::size(kMigrations) - 1].version; }

Store::Store(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}
Store::Store(Store&& o) noexcept
    : path_(std::move(o.path_)),
      db_(std::exchange(o.db_, nullptr)),
      has_build_column_(o.has_build_column_),
      has_fingerprint_column_(o.has_fingerprint_column_),
      has_ssm_columns_(o.has_ssm_columns_), has_delivery_position_(o.has_delivery_position_),
      has_inputs_column_(o.has_inputs_column_) {}
Store& Store::operator=(Store&& o) noexcept {
  if (this != &o) {
    close();
    path_ = std::move(o.path_);
    db_ = std::exchange(o.db_, nullptr);
    has_build_column_ = o.has_build_column_;
    has_fingerprint_column_ = o.has_fingerprint_column_;
    has_ssm_columns_ = o.has_ssm_columns_;
    has_delivery_position_ = o.has_delivery_position_;
    has_inputs_column_ = o.has_inputs_column_;
  }
  return *this;
}
Store::~Store() { close(); }
void Store::close() {
  if (db_) sqlite3_close(db_);
  db_ = nullptr;
}

Expected<Store> Store::open(const std::string& path, Mode mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  const bool must_exist = mode != Mode::kCreate;
  if (must_exist && !exists)
    return Error{"results database '" + path + "' does not exist"};
  if (exists && !fs::is_regular_file(path, ec))
    return Error{"results database '" + path + "' is not a regular file"};
  if (!exists) {  // kCreate: say which folder is wrong (SQLite's errno is that of its last attempt)
    const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
    if (!fs::is_directory(dir, ec)) return Error{"results database '" + path + "': folder '" + dir.string() + "' does not exist"};
    if (access(dir.c_str(), W_OK | X_OK) != 0)
      return Error{"results database '" + path + "' cannot be created: folder '" + dir.string() + "' is not writable (" +
                   std::strerror(errno) + ")"};
  }

  // Always a URI, so ATTACH (merge) may pass its inputs' read-only URIs too.
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_URI;
  if (mode == Mode::kCreate) flags |= SQLITE_OPEN_CREATE;
  sqlite3* raw = nullptr;
  bool read_only = mode == Mode::kReadOnly;
  const ReadOnlyUri ro = read_only_uri(path);
  int rc = read_only ? sqlite3_open_v2(ro.uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_URI, nullptr)
                     : sqlite3_open_v2(file_uri(path, "").c_str(), &raw, flags, nullptr);
  if (rc != SQLITE_OK && mode == Mode::kExisting) {
    // A store we may only read (e.g. a committed baseline on a read-only mount).
    sqlite3_close(raw);
    raw = nullptr;
    rc = sqlite3_open_v2(ro.uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_URI, nullptr);
    read_only = true;
  }
  Store store(path, raw);  // closes raw on every return below
  if (rc != SQLITE_OK) return sql_error(path, raw, "cannot open");
  // Sweep workers are separate processes writing the same file: wait for the lock, do not fail.
  sqlite3_busy_timeout(raw, 30000);

  if (must_exist) {
    auto has_table = table_exists(path, raw, "schema_version");
    std::error_code shm_ec;
    if (!has_table && read_only && ro.has_log && !fs::exists(path + "-shm", shm_ec))
      return Error{"results database '" + path + "': its write-ahead log '" + path +
                   "-wal' holds runs not yet in the file; reading it needs '" + path +
                   "-shm', which is missing and cannot be created in this folder: read it where the folder is "
                   "writable, or from a copy of both files"};
    AC_ASSIGN_OR_RETURN(const bool has, std::move(has_table));
    if (!has) return Error{"results database '" + path + "' is not an autocast results store (no schema_version table)"};
  }
  if (!read_only) {
    {
      Stmt wal(raw, "PRAGMA journal_mode = WAL");
      if (!wal.step()) return sql_error(path, raw, "cannot switch to WAL mode");
    }
    // WAL + NORMAL survives a killed process (only power loss may drop the last commit).
    AC_TRY(exec(path, raw, "PRAGMA synchronous = NORMAL", "cannot set synchronous"));
    AC_TRY(migrate(path, raw));
    // Put the schema into the database file itself at once: a connection that finds a database file
    // of zero pages next to a -wal file deletes the log (SQLite's pager), which would lose every run
    // of a sweep whose log was never checkpointed. PASSIVE: never waits for other connections.
    // BUSY: another connection is checkpointing right now, which does the same.
    const int ck = sqlite3_wal_checkpoint_v2(raw, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
    if (ck != SQLITE_OK && ck != SQLITE_BUSY) return sql_error(path, raw, "cannot checkpoint the write-ahead log");
  } else {
    AC_ASSIGN_OR_RETURN(const int v, read_version(path, raw));
    if (v > latest_schema_version())
      return Error{"results database '" + path + "' has schema version " + std::to_string(v) +
                   ", newer than this program's " + std::to_string(latest_schema_version()) + ": use a newer autocast"};
    if (v < kOldestReadOnlyVersion)
      return Error{"results database '" + path + "' has schema version " + std::to_string(v) + "; reading needs " +
                   std::to_string(kOldestReadOnlyVersion) + ".." + std::to_string(latest_schema_version()) +
                   " (a sweep or run writing into it migrates it)"};
    store.has_build_column_ = v >= 4;
    store.has_fingerprint_column_ = v >= 5;
    store.has_ssm_columns_ = v >= 6;
    store.has_delivery_position_ = v >= 9;
    store.has_inputs_column_ = v >= 10;
  }
  return store;
}

Expected<int> Store::schema_version() const { return read_version(path_, db_); }

Status Store::checkpoint() {
  const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  if (rc != SQLITE_OK) return sql_error(path_, db_, "cannot checkpoint the write-ahead log");
  return ok_status();
}

Expected<std::string> Store::journal_mode() const {
  Stmt s(db_, "PRAGMA journal_mode");
  if (!s.step()) return sql_error(path_, db_, "cannot read journal_mode");
  return s.text(0);
}

Status Store::write_run(const RunRecord& run, const std::optional<RunResult>& result,
                        const std::vector<SeriesRow>& series, const std::vector<ScheduleRow>& schedules,
                        const std::vector<DeliveryRow>& deliveries, const RunExtras& extras) {
  if (run.run_id.empty()) return Error{"results database '" + path_ + "': a run needs a non-empty run_id"};
  Transaction tx(path_, db_);
  AC_TRY(tx.begin());
  const std::string where = "run '" + run.run_id + "'";

  for (const char* sql : {"DELETE FROM outcomes WHERE run_id = ?1", "DELETE FROM series WHERE run_id = ?1",
                          "DELETE FROM schedules WHERE run_id = ?1", "DELETE FROM deliveries WHERE run_id = ?1",
                          "DELETE FROM defense WHERE run_id = ?1", "DELETE FROM awareness WHERE run_id = ?1",
                          "DELETE FROM equipped WHERE run_id = ?1", "DELETE FROM rsus WHERE run_id = ?1",
                          "DELETE FROM geo WHERE run_id = ?1", "DELETE FROM collective_perception WHERE run_id = ?1",
                          "DELETE FROM run_prr WHERE run_id = ?1", "DELETE FROM cp_series WHERE run_id = ?1"}) {
    Stmt del(db_, sql);
    del.bind(1, run.run_id);
    del.step();
    if (!del.ok()) return sql_error(path_, db_, "cannot replace " + where);
  }
  {
    Stmt s(db_,
           "INSERT OR REPLACE INTO runs (run_id, scenario, mode, params_json, seed, program_version, status, "
           "error, wall_s, sim_s, build, inputs_json, created) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, "
           "?12, (SELECT COALESCE(MAX(created), 0) + 1 FROM runs))");
    s.bind(1, run.run_id);
    s.bind(2, run.scenario);
    s.bind(3, run.mode);
    s.bind(4, run.params_json);
    s.bind(5, static_cast<std::int64_t>(run.seed));
    s.bind(6, run.program_version);
    s.bind(7, std::string(run_status_name(run.status)));
    s.bind(8, run.error);
    s.bind(9, run.wall_s);
    s.bind(10, run.sim_s);
    s.bind(11, run.build);
    s.bind(12, inputs_to_json(run.inputs));
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write " + where + " to table runs");
  }
  if (result) {
    Stmt s(db_,
           "INSERT INTO outcomes (run_id, outcome, closest_distance_m, crash_time_s, reaction_time_s, "
           "aware_own_s, aware_shared_s, awareness_source, reward_ratio, object_loss_rate, "
           "scheduled_latency_ms, staleness_ms, delivered_scheduled_ratio, fingerprint, min_ttc_s, pet_s, "
           "max_drac_mps2, closest_in_conflict_m) "
           "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)");
    s.bind(1, run.run_id);
    s.bind(2, std::string(outcome_name(result->outcome)));
    s.bind(3, finite_or_null(result->closest_distance_m));
    s.bind(4, result->crash_time_s);
    s.bind(5, result->reaction_time_s);
    s.bind(6, result->aware_own_s);
    s.bind(7, result->aware_shared_s);
    if (result->awareness_source) {
      s.bind(8, std::string(awareness_source_name(*result->awareness_source)));
    } else {
      s.bind_null(8);
    }
    s.bind(9, result->reward_ratio);
    s.bind(10, result->object_loss_rate);
    s.bind(11, result->scheduled_latency_ms);
    s.bind(12, result->staleness_ms);
    s.bind(13, result->delivered_scheduled_ratio);
    s.bind(14, result->fingerprint);
    s.bind(15, finite_or_null(result->min_ttc_s));
    s.bind(16, finite_or_null(result->pet_s));
    s.bind(17, result->max_drac_mps2);
    s.bind(18, finite_or_null(result->closest_in_conflict_m));
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the outcome of " + where);
  }
  if (result && result->defense) {
    Stmt s(db_, "INSERT INTO defense (run_id, malicious, malicious_rejected, honest, honest_rejected) "
                "VALUES (?1, ?2, ?3, ?4, ?5)");
    const DefenseCounts& d = *result->defense;
    s.bind(1, run.run_id);
    s.bind(2, static_cast<std::int64_t>(d.malicious));
    s.bind(3, static_cast<std::int64_t>(d.malicious_rejected));
    s.bind(4, static_cast<std::int64_t>(d.honest));
    s.bind(5, static_cast<std::int64_t>(d.honest_rejected));
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the defence counts of " + where);
  }
  if (result && result->awareness_ratio) {
    Stmt s(db_, "INSERT INTO awareness (run_id, radius_m, own, combined, samples) VALUES (?1, ?2, ?3, ?4, ?5)");
    const AwarenessRatio& a = *result->awareness_ratio;
    s.bind(1, run.run_id);
    s.bind(2, a.radius_m);
    s.bind(3, a.own);
    s.bind(4, a.combined);
    s.bind(5, static_cast<std::int64_t>(a.samples));
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the awareness ratio of " + where);
  }
  if (result && result->collective_perception) {
    const CollectivePerception& c = *result->collective_perception;
    Stmt s(db_, "INSERT INTO collective_perception (run_id, objects_sent, vehicle_seconds, aoi_samples, aoi_mean_ms, "
                "aoi_p95_ms, aoi_max_ms, cbr_samples, cbr_mean, cbr_max, conflicts, contacts) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)");
    s.bind(1, run.run_id);
    s.bind(2, c.objects_sent);
    s.bind(3, c.vehicle_seconds);
    s.bind(4, c.aoi_samples);
    s.bind(5, c.aoi_mean_ms);
    s.bind(6, c.aoi_p95_ms);
    s.bind(7, c.aoi_max_ms);
    s.bind(8, c.cbr_samples);
    s.bind(9, c.cbr_mean);
    s.bind(10, c.cbr_max);
    s.bind(11, c.conflicts);
    s.bind(12, c.contacts);
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the collective-perception figures of " + where);
    Stmt p(db_, "INSERT INTO run_prr (run_id, distance_lo_m, distance_hi_m, intended, received) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (const PrrDistanceBin& b : c.prr) {
      p.reset();
      p.bind(1, run.run_id);
      p.bind(2, b.lo_m);
      p.bind(3, b.hi_m);
      p.bind(4, b.intended);
      p.bind(5, b.received);
      p.step();
      if (!p.ok()) return sql_error(path_, db_, "cannot write the PRR vs distance of " + where);
    }
    Stmt t(db_, "INSERT INTO cp_series (run_id, t_s, equipped, awareness_samples, awareness_own, awareness_combined, "
                "cbr_mean, objects_sent, objects_delivered) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    for (const CpIntervalRow& row : c.series) {
      t.reset();
      t.bind(1, run.run_id);
      t.bind(2, row.t_s);
      t.bind(3, static_cast<std::int64_t>(row.equipped));
      t.bind(4, row.awareness_samples);
      t.bind(5, row.awareness_own);
      t.bind(6, row.awareness_combined);
      t.bind(7, row.cbr_mean);
      t.bind(8, row.objects_sent);
      t.bind(9, row.objects_delivered);
      t.step();
      if (!t.ok()) return sql_error(path_, db_, "cannot write the collective-perception series of " + where);
    }
  }
  if (result && result->cpm) {
    const CpmFigures& f = *result->cpm;
    std::string hist = "[";
    for (std::size_t k = 0; k < f.objects_histogram.size(); ++k) hist += (k ? "," : "") + std::to_string(f.objects_histogram[k]);
    hist += "]";
    Stmt s(db_, "INSERT INTO cpm (run_id, messages, segments, objects, bytes, with_sensor_info, vehicle_seconds, objects_histogram) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
    s.bind(1, run.run_id);
    s.bind(2, f.messages);
    s.bind(3, f.segments);
    s.bind(4, f.objects);
    s.bind(5, f.bytes);
    s.bind(6, f.with_sensor_info);
    s.bind(7, f.vehicle_seconds);
    s.bind(8, hist);
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the CPM figures of " + where);
  }
  for (const std::string& v : extras.equipped) {
    Stmt s(db_, "INSERT INTO equipped (run_id, vehicle) VALUES (?1, ?2)");
    s.bind(1, run.run_id);
    s.bind(2, v);
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the equipped vehicles of " + where);
  }
  for (const RsuRow& r : extras.rsus) {
    Stmt s(db_, "INSERT INTO rsus (run_id, rsu, x_m, y_m) VALUES (?1, ?2, ?3, ?4)");
    s.bind(1, run.run_id);
    s.bind(2, r.rsu);
    s.bind(3, r.x_m);
    s.bind(4, r.y_m);
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the RSUs of " + where);
  }
  if (extras.geo) {
    Stmt s(db_, "INSERT INTO geo (run_id, proj, offset_x_m, offset_y_m) VALUES (?1, ?2, ?3, ?4)");
    s.bind(1, run.run_id);
    s.bind(2, extras.geo->proj);
    s.bind(3, extras.geo->offset_x_m);
    s.bind(4, extras.geo->offset_y_m);
    s.step();
    if (!s.ok()) return sql_error(path_, db_, "cannot write the geo reference of " + where);
  }
  {
    Stmt s(db_, "INSERT INTO series (run_id, t_s, actor, x_m, y_m, heading_rad, speed_mps) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    for (std::size_t k = 0; k < series.size(); ++k) {
      const SeriesRow& r = series[k];
      s.reset();
      s.bind(1, run.run_id);
      s.bind(2, r.t_s);
      s.bind(3, r.actor);
      s.bind(4, r.x_m);
      s.bind(5, r.y_m);
      s.bind(6, r.heading_rad);
      s.bind(7, r.speed_mps);
      s.step();
      if (!s.ok())
        return sql_error(path_, db_, "cannot write series row " + std::to_string(k) + " (actor '" + r.actor +
                                         "', t=" + std::to_string(r.t_s) + " s) of " + where);
    }
  }
  {
    Stmt s(db_, "INSERT INTO schedules (run_id, t_s, frame, sender, object, receivers, reward) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    for (std::size_t k = 0; k < schedules.size(); ++k) {
      const ScheduleRow& r = schedules[k];
      s.reset();
      s.bind(1, run.run_id);
      s.bind(2, r.t_s);
      s.bind(3, static_cast<std::int64_t>(r.frame));
      s.bind(4, r.sender);
      s.bind(5, r.object);
      s.bind(6, nlohmann::json(r.receivers).dump());
      s.bind(7, r.reward);
      s.step();
      if (!s.ok()) return sql_error(path_, db_, "cannot write schedule row " + std::to_string(k) + " of " + where);
    }
  }
  {
    Stmt s(db_, "INSERT INTO deliveries (run_id, t_s, sender, receiver, object, bytes, delivered, latency_ms, x_m, y_m) "
                "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
    for (std::size_t k = 0; k < deliveries.size(); ++k) {
      const DeliveryRow& r = deliveries[k];
      s.reset();
      s.bind(1, run.run_id);
      s.bind(2, r.t_s);
      s.bind(3, r.sender);
      s.bind(4, r.receiver);
      s.bind(5, r.object);
      s.bind(6, r.bytes);
      s.bind(7, static_cast<std::int64_t>(r.delivered ? 1 : 0));
      s.bind(8, r.latency_ms);
      s.bind(9, r.x_m);
      s.bind(10, r.y_m);
      s.step();
      if (!s.ok()) return sql_error(path_, db_, "cannot write delivery row " + std::to_string(k) + " of " + where);
    }
  }
  return tx.commit();
}

Expected<bool> Store::has_run(const std::string& run_id) const {
  Stmt s(db_, "SELECT 1 FROM runs WHERE run_id = ?1");
  s.bind(1, run_id);
  const bool found = s.step();
  if (!s.ok()) return sql_error(path_, db_, "cannot look up run '" + run_id + "'");
  return found;
}

Expected<RunRecord> Store::load_run(const std::string& run_id) const {
  Stmt s(db_, ("SELECT " + run_columns(has_build_column_, has_inputs_column_) + " FROM runs r WHERE r.run_id = ?1").c_str());
  s.bind(1, run_id);
  if (!s.step()) {
    if (!s.ok()) return sql_error(path_, db_, "cannot read run '" + run_id + "'");
    return Error{"run id '" + run_id + "' is not in results database '" + path_ + "'"};
  }
  return read_run(path_, s, db_);
}

Expected<std::vector<RunRecord>> Store::list_runs() const {
  Stmt s(db_, ("SELECT " + run_columns(has_build_column_, has_inputs_column_) + " FROM runs r ORDER BY r.created, r.run_id").c_str());
  std::vector<RunRecord> out;
  while (s.step()) {
    AC_ASSIGN_OR_RETURN(auto r, read_run(path_, s, db_));
    out.push_back(std::move(r));
  }
  if (!s.ok()) return sql_error(path_, db_, "cannot list runs");
  return out;
}

Expected<std::vector<OutcomeRow>> Store::load_outcomes() const {
  Stmt s(db_, ("SELECT " + run_columns(has_build_column_, has_inputs_column_) +
               ", o.outcome, o.closest_distance_m, o.crash_time_s, o.reaction_time_s, o.aware_own_s, "
               "o.aware_shared_s, o.awareness_source, o.reward_ratio, o.object_loss_rate, "
               "o.scheduled_latency_ms, o.staleness_ms, o.delivered_scheduled_ratio, " +
               std::string(has_fingerprint_column_ ? "o.fingerprint" : "''") +
               std::string(has_ssm_columns_ ? ", o.min_ttc_s, o.pet_s, o.max_drac_mps2, o.closest_in_conflict_m"
                                            : ", NULL, NULL, NULL, NULL") +
               " FROM runs r "
               "JOIN outcomes o ON o.run_id = r.run_id "
               "ORDER BY r.created, r.run_id")
                  .c_str());
  std::vector<OutcomeRow> out;
  while (s.step()) {
    AC_ASSIGN_OR_RETURN(auto run, read_run(path_, s, db_));
    OutcomeRow row{std::move(run), {}};
    constexpr int k = kRunColumnCount;  // the first outcome column
    auto outcome = parse_outcome(s.text(k));
    if (!outcome.ok()) return Error{"results database '" + path_ + "', run '" + row.run.run_id + "': " + outcome.error().message};
    RunResult& r = row.result;
    r.outcome = *outcome;
    r.closest_distance_m = s.is_null(k + 1) ? std::numeric_limits<double>::infinity() : s.real(k + 1);
    r.crash_time_s = s.opt_real(k + 2);
    r.reaction_time_s = s.opt_real(k + 3);
    r.aware_own_s = s.opt_real(k + 4);
    r.aware_shared_s = s.opt_real(k + 5);
    if (!s.is_null(k + 6)) {
      auto src = parse_awareness_source(s.text(k + 6));
      if (!src.ok()) return Error{"results database '" + path_ + "', run '" + row.run.run_id + "': " + src.error().message};
      r.awareness_source = *src;
    }
    r.reward_ratio = s.opt_real(k + 7);
    r.object_loss_rate = s.opt_real(k + 8);
    r.scheduled_latency_ms = s.opt_real(k + 9);
    r.staleness_ms = s.opt_real(k + 10);
    r.delivered_scheduled_ratio = s.opt_real(k + 11);
    r.fingerprint = s.text(k + 12);
    const auto inf_if_null = [&](int c) { return s.is_null(c) ? std::numeric_limits<double>::infinity() : s.real(c); };
    r.min_ttc_s = inf_if_null(k + 13);
    r.pet_s = inf_if_null(k + 14);
    r.max_drac_mps2 = s.is_null(k + 15) ? 0.0 : s.real(k + 15);
    r.closest_in_conflict_m = inf_if_null(k + 16);
    out.push_back(std::move(row));
  }
  if (!s.ok()) return sql_error(path_, db_, "cannot read outcomes");
  AC_ASSIGN_OR_RETURN(const bool has_defense, table_exists(path_, db_, "defense"));  // from version 7
  if (!has_defense) return out;
  std::map<std::string, std::size_t> index;
  for (std::size_t k = 0; k < out.size(); ++k) index[out[k].run.run_id] = k;
  Stmt d(db_, "SELECT run_id, malicious, malicious_rejected, honest, honest_rejected FROM defense");
  while (d.step())
    if (const auto it = index.find(d.text(0)); it != index.end())
      out[it->second].result.defense = DefenseCounts{d.int64(1), d.int64(2), d.int64(3), d.int64(4)};
  if (!d.ok()) return sql_error(path_, db_, "cannot read the defence counts");
  AC_ASSIGN_OR_RETURN(const bool has_awareness, table_exists(path_, db_, "awareness"));  // from version 8
  if (!has_awareness) return out;
  Stmt a(db_, "SELECT run_id, radius_m, own, combined, samples FROM awareness");
  while (a.step())
    if (const auto it = index.find(a.text(0)); it != index.end())
      out[it->second].result.awareness_ratio = AwarenessRatio{a.real(1), a.real(2), a.real(3), a.int64(4)};
  if (!a.ok()) return sql_error(path_, db_, "cannot read the awareness ratios");
  AC_ASSIGN_OR_RETURN(const bool has_cp, table_exists(path_, db_, "collective_perception"));  // from version 9
  if (!has_cp) return out;
  Stmt c(db_, "SELECT run_id, objects_sent, vehicle_seconds, aoi_samples, aoi_mean_ms, aoi_p95_ms, aoi_max_ms, "
              "cbr_samples, cbr_mean, cbr_max, conflicts, contacts FROM collective_perception");
  while (c.step())
    if (const auto it = index.find(c.text(0)); it != index.end())
      out[it->second].result.collective_perception =
          CollectivePerception{c.int64(1), c.real(2), c.int64(3), c.real(4), c.real(5), c.real(6), c.int64(7),
                               c.real(8), c.real(9), c.int64(10), c.int64(11), {}, {}};
  if (!c.ok()) return sql_error(path_, db_, "cannot read the collective-perception figures");
  Stmt p(db_, "SELECT run_id, distance_lo_m, distance_hi_m, intended, received FROM run_prr ORDER BY run_id, distance_lo_m");
  while (p.step())
    if (const auto it = index.find(p.text(0)); it != index.end() && out[it->second].result.collective_perception)
      out[it->second].result.collective_perception->prr.push_back({p.real(1), p.real(2), p.int64(3), p.int64(4)});
  if (!p.ok()) return sql_error(path_, db_, "cannot read the PRR vs distance");
  Stmt t(db_, "SELECT run_id, t_s, equipped, awareness_samples, awareness_own, awareness_combined, cbr_mean, objects_sent, "
              "objects_delivered FROM cp_series ORDER BY run_id, t_s");
  while (t.step())
    if (const auto it = index.find(t.text(0)); it != index.end() && out[it->second].result.collective_perception)
      out[it->second].result.collective_perception->series.push_back(
          {t.real(1), static_cast<int>(t.int64(2)), t.int64(3), t.real(4), t.real(5), t.real(6), t.int64(7), t.int64(8)});
  if (!t.ok()) return sql_error(path_, db_, "cannot read the collective-perception series");
  AC_ASSIGN_OR_RETURN(const bool has_cpm, table_exists(path_, db_, "cpm"));  // from version 11
  if (!has_cpm) return out;
  Stmt m(db_, "SELECT run_id, messages, segments, objects, bytes, with_sensor_info, vehicle_seconds, objects_histogram FROM cpm");
  while (m.step())
    if (const auto it = index.find(m.text(0)); it != index.end()) {
      CpmFigures f{m.int64(1), m.int64(2), m.int64(3), m.int64(4), m.int64(5), m.real(6), {}};
      const auto hist = nlohmann::json::parse(m.text(7), nullptr, /*allow_exceptions=*/false);
      if (hist.is_array())
        for (const auto& n : hist)
          if (n.is_number_integer()) f.objects_histogram.push_back(n.get<std::int64_t>());
      out[it->second].result.cpm = std::move(f);
    }
  if (!m.ok()) return sql_error(path_, db_, "cannot read the CPM figures");
  return out;
}

Expected<RunExtras> Store::load_extras(const std::string& run_id) const {
  if (auto has = has_run(run_id); !has.ok() || !*has)
    return has.ok() ? Error{"run id '" + run_id + "' is not in results database '" + path_ + "'"} : has.error();
  RunExtras out;
  AC_ASSIGN_OR_RETURN(const bool has_tables, table_exists(path_, db_, "geo"));  // from version 8
  if (!has_tables) return out;
  Stmt e(db_, "SELECT vehicle FROM equipped WHERE run_id = ?1 ORDER BY rowid");
  e.bind(1, run_id);
  while (e.step()) out.equipped.push_back(e.text(0));
  if (!e.ok()) return sql_error(path_, db_, "cannot read the equipped vehicles of run '" + run_id + "'");
  Stmt r(db_, "SELECT rsu, x_m, y_m FROM rsus WHERE run_id = ?1 ORDER BY rowid");
  r.bind(1, run_id);
  while (r.step()) out.rsus.push_back({r.text(0), r.real(1), r.real(2)});
  if (!r.ok()) return sql_error(path_, db_, "cannot read the RSUs of run '" + run_id + "'");
  Stmt g(db_, "SELECT proj, offset_x_m, offset_y_m FROM geo WHERE run_id = ?1");
  g.bind(1, run_id);
  if (g.step()) out.geo = GeoReference{g.text(0), g.real(1), g.real(2)};
  if (!g.ok()) return sql_error(path_, db_, "cannot read the geo reference of run '" + run_id + "'");
  return out;
}

Expected<std::vector<SeriesRow>> Store::load_series(const std::string& run_id) const {
  if (auto has = has_run(run_id); !has.ok() || !*has)
    return has.ok() ? Error{"run id '" + run_id + "' is not in results database '" + path_ + "'"} : has.error();
  Stmt s(db_, "SELECT t_s, actor, x_m, y_m, heading_rad, speed_mps FROM series WHERE run_id = ?1 ORDER BY rowid");
  s.bind(1, run_id);
  std::vector<SeriesRow> out;
  while (s.step()) out.push_back({s.real(0), s.text(1), s.real(2), s.real(3), s.real(4), s.real(5)});
  if (!s.ok()) return sql_error(path_, db_, "cannot read the series of run '" + run_id + "'");
  return out;
}

Expected<std::vector<ScheduleRow>> Store::load_schedules(const std::string& run_id) const {
  if (auto has = has_run(run_id); !has.ok() || !*has)
    return has.ok() ? Error{"run id '" + run_id + "' is not in results database '" + path_ + "'"} : has.error();
  Stmt s(db_, "SELECT t_s, frame, sender, object, receivers, reward FROM schedules WHERE run_id = ?1 ORDER BY rowid");
  s.bind(1, run_id);
  std::vector<ScheduleRow> out;
  while (s.step()) {
    ScheduleRow r{s.real(0), static_cast<int>(s.int64(1)), s.text(2), s.int64(3), {}, s.real(5)};
    const auto j = nlohmann::json::parse(s.text(4), nullptr, /*allow_exceptions=*/false);
    if (!j.is_array()) return Error{"results database '" + path_ + "': receivers of run '" + run_id + "' is not a JSON array"};
    for (const auto& e : j) {
      if (!e.is_string()) return Error{"results database '" + path_ + "': receivers of run '" + run_id + "' holds a non-string"};
      r.receivers.push_back(e.get<std::string>());
    }
    out.push_back(std::move(r));
  }
  if (!s.ok()) return sql_error(path_, db_, "cannot read the schedules of run '" + run_id + "'");
  return out;
}

Expected<std::vector<DeliveryRow>> Store::load_deliveries(const std::string& run_id) const {
  if (auto has = has_run(run_id); !has.ok() || !*has)
    return has.ok() ? Error{"run id '" + run_id + "' is not in results database '" + path_ + "'"} : has.error();
  const std::string sql = std::string("SELECT t_s, sender, receiver, object, bytes, delivered, latency_ms") +
                          (has_delivery_position_ ? ", x_m, y_m" : "") + " FROM deliveries WHERE run_id = ?1 ORDER BY rowid";
  Stmt s(db_, sql.c_str());
  s.bind(1, run_id);
  std::vector<DeliveryRow> out;
  while (s.step()) {
    out.push_back({s.real(0), s.text(1), s.text(2), s.int64(3), s.int64(4), s.int64(5) != 0, s.opt_real(6),
                   has_delivery_position_ ? s.opt_real(7) : std::nullopt, has_delivery_position_ ? s.opt_real(8) : std::nullopt});
  }
  if (!s.ok()) return sql_error(path_, db_, "cannot read the deliveries of run '" + run_id + "'");
  return out;
}

namespace {

std::string outcome_summary(const RunResult& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s, closest %.3f m, fingerprint '%s'", outcome_name(r.outcome), r.closest_distance_m,
                r.fingerprint.c_str());
  return buf;
}

}  // namespace

Expected<MergeStats> Store::merge_into(const std::string& out_path, const std::vector<std::string>& inputs,
                                       const MergeOptions& options) {
  namespace fs = std::filesystem;
  if (inputs.empty()) return Error{"merge needs at least one input database"};
  std::error_code ec;
  if (fs::exists(out_path, ec))
    return Error{"merge output '" + out_path + "' already exists; merge into a new file (list it as an input to keep its runs)"};
  // Read every input and decide which copy of each run id is kept, before touching the output, so
  // a conflict or a typo writes nothing.
  struct Pick {
    std::size_t input = 0;
    RunRecord run;
    std::optional<RunResult> result;
  };
  std::map<std::string, Pick> picks;
  MergeStats stats;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const std::string& in = inputs[k];
    AC_ASSIGN_OR_RETURN(const Store src, open(in, Mode::kReadOnly));
    AC_ASSIGN_OR_RETURN(const int v, src.schema_version());
    if (v != latest_schema_version())  // its columns differ from the output's
      return Error{"merge input '" + in + "' has schema version " + std::to_string(v) + ", expected " +
                   std::to_string(latest_schema_version()) + " (a sweep or run writing into it migrates it)"};
    AC_ASSIGN_OR_RETURN(auto runs, src.list_runs());
    AC_ASSIGN_OR_RETURN(auto outcomes, src.load_outcomes());
    std::map<std::string, RunResult> result_of;
    for (auto& o : outcomes) result_of.emplace(o.run.run_id, std::move(o.result));
    stats.runs_read += static_cast<int>(runs.size());
    for (auto& r : runs) {
      Pick cand{k, std::move(r), std::nullopt};
      if (auto it = result_of.find(cand.run.run_id); it != result_of.end()) cand.result = it->second;
      const bool cand_ok = cand.run.status == RunStatus::kOk && cand.result;
      auto [it, fresh] = picks.try_emplace(cand.run.run_id, cand);
      if (fresh) continue;
      Pick& kept = it->second;
      const bool kept_ok = kept.run.status == RunStatus::kOk && kept.result;
      if (kept_ok && cand_ok) {
        if (*kept.result == *cand.result) {
          ++stats.duplicates;
          continue;
        }
        return Error{"run " + cand.run.run_id + " is ok in both '" + inputs[kept.input] + "' (" +
                     outcome_summary(*kept.result) + ") and '" + in + "' (" + outcome_summary(*cand.result) +
                     ") with different outcomes; merge only one of them, or re-run the run"};
      }
      if (cand_ok) {  // ok beats failed, whichever input came first
        kept = std::move(cand);
        ++stats.failed_replaced;
      } else if (kept_ok) {
        ++stats.failed_replaced;
      } else {
        ++stats.duplicates;  // both failed: the first input's copy stays
      }
    }
  }
  if (!options.allow_mixed_builds) {
    std::map<std::string, std::pair<std::size_t, std::set<std::size_t>>> builds;  // label -> runs, inputs
    for (const auto& [id, p] : picks) {
      auto& b = builds[p.run.build.empty() ? std::string("unknown") : p.run.build];
      ++b.first;
      b.second.insert(p.input);
    }
    if (builds.size() > 1) {
      std::string found;
      for (const auto& [build, b] : builds) {
        found += found.empty() ? "" : "; ";
        found += std::to_string(b.first) + (b.first == 1 ? " run" : " runs") + " from build " + build + " (";
        std::size_t shown = 0;
        for (std::size_t i : b.second) found += (shown++ ? ", " : "") + inputs[i];
        found += ")";
      }
      return Error{"merge: the inputs hold runs of " + std::to_string(builds.size()) + " builds: " + found +
                   ": results of different code would mix; pass --allow-mixed-builds to merge them anyway"};
    }
  }

  AC_ASSIGN_OR_RETURN(const Store out, open(out_path, Mode::kCreate));
  sqlite3* db = out.db_;
  AC_TRY(exec(out_path, db, "CREATE TEMP TABLE pick (run_id TEXT PRIMARY KEY NOT NULL)", "cannot prepare the merge"));
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const std::string& in = inputs[k];
    std::vector<std::string> ids;
    for (const auto& [id, p] : picks)
      if (p.input == k) ids.push_back(id);
    ++stats.inputs;
    if (ids.empty()) continue;
    {
      Stmt attach(db, "ATTACH DATABASE ?1 AS src");
      attach.bind(1, read_only_uri(in).uri);  // read-only: no -wal/-shm beside the input
      attach.step();
      if (!attach.ok()) return sql_error(out_path, db, "cannot attach '" + in + "'");
    }
    Status st = [&]() -> Status {
      Transaction tx(out_path, db);
      AC_TRY(tx.begin());
      AC_TRY(exec(out_path, db, "DELETE FROM temp.pick", "cannot prepare the merge"));
      {
        Stmt ins(db, "INSERT INTO temp.pick (run_id) VALUES (?1)");
        for (const auto& id : ids) {
          ins.reset();
          ins.bind(1, id);
          ins.step();
          if (!ins.ok()) return sql_error(out_path, db, "cannot prepare the merge of '" + in + "'");
        }
      }
      // Only the picked runs of this input; the output is new, so nothing is there to replace.
#define AC_PICKED " WHERE run_id IN (SELECT run_id FROM temp.pick)"
      static constexpr const char* kSteps[] = {
          "INSERT INTO main.runs (run_id, scenario, mode, params_json, seed, program_version, "
          "status, error, wall_s, sim_s, build, inputs_json, created) SELECT run_id, scenario, mode, params_json, seed, "
          "program_version, status, error, wall_s, sim_s, build, inputs_json, "
          "(SELECT COALESCE(MAX(created), 0) FROM main.runs) + created FROM src.runs" AC_PICKED " ORDER BY created",
          "INSERT INTO main.outcomes (run_id, outcome, closest_distance_m, crash_time_s, reaction_time_s, "
          "aware_own_s, aware_shared_s, awareness_source, reward_ratio, object_loss_rate, scheduled_latency_ms, "
          "staleness_ms, delivered_scheduled_ratio, fingerprint, min_ttc_s, pet_s, max_drac_mps2, closest_in_conflict_m) "
          "SELECT run_id, outcome, closest_distance_m, crash_time_s, "
          "reaction_time_s, aware_own_s, aware_shared_s, awareness_source, reward_ratio, object_loss_rate, "
          "scheduled_latency_ms, staleness_ms, delivered_scheduled_ratio, fingerprint, min_ttc_s, pet_s, max_drac_mps2, "
          "closest_in_conflict_m FROM src.outcomes" AC_PICKED,
          "INSERT INTO main.series (run_id, t_s, actor, x_m, y_m, heading_rad, speed_mps) SELECT run_id, t_s, "
          "actor, x_m, y_m, heading_rad, speed_mps FROM src.series" AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.schedules (run_id, t_s, frame, sender, object, receivers, reward) SELECT run_id, t_s, "
          "frame, sender, object, receivers, reward FROM src.schedules" AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.deliveries (run_id, t_s, sender, receiver, object, bytes, delivered, latency_ms, x_m, y_m) "
          "SELECT run_id, t_s, sender, receiver, object, bytes, delivered, latency_ms, x_m, y_m FROM src.deliveries"
          AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.defense (run_id, malicious, malicious_rejected, honest, honest_rejected) SELECT run_id, "
          "malicious, malicious_rejected, honest, honest_rejected FROM src.defense" AC_PICKED,
          "INSERT INTO main.awareness SELECT run_id, radius_m, own, combined, samples FROM src.awareness" AC_PICKED,
          "INSERT INTO main.equipped (run_id, vehicle) SELECT run_id, vehicle FROM src.equipped" AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.rsus (run_id, rsu, x_m, y_m) SELECT run_id, rsu, x_m, y_m FROM src.rsus" AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.geo SELECT run_id, proj, offset_x_m, offset_y_m FROM src.geo" AC_PICKED,
          "INSERT INTO main.collective_perception SELECT * FROM src.collective_perception" AC_PICKED,
          "INSERT INTO main.run_prr (run_id, distance_lo_m, distance_hi_m, intended, received) SELECT run_id, "
          "distance_lo_m, distance_hi_m, intended, received FROM src.run_prr" AC_PICKED " ORDER BY rowid",
          "INSERT INTO main.cp_series SELECT * FROM src.cp_series" AC_PICKED " ORDER BY rowid",
      };
#undef AC_PICKED
      for (const char* sql : kSteps)
        AC_TRY(exec(out_path, db, sql, "cannot merge '" + in + "'"));
      return tx.commit();
    }();
    (void)exec(out_path, db, "DETACH DATABASE src", "cannot detach");
    if (!st.ok()) return st.error();
  }
  Stmt n(db, "SELECT COUNT(*) FROM runs");
  if (!n.step()) return sql_error(out_path, db, "cannot count runs");
  stats.runs_written = static_cast<int>(n.int64(0));
  return stats;
}

}  // namespace autocast::results
