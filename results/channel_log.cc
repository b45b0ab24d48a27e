#include "results/channel_log.h"

#include <sqlite3.h>

#include <memory>

namespace autocast::results {
namespace {

struct DbCloser { void operator()(sqlite3* d) const { sqlite3_close(d); } };
struct StmtFinalizer { void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); } };
using Db = std::unique_ptr<sqlite3, DbCloser>;
using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalizer>;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS channel_studies (
  study_id TEXT PRIMARY KEY, parameters TEXT NOT NULL, summary TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
CREATE TABLE IF NOT EXISTS packet_log (
  study_id TEXT NOT NULL, packet INTEGER NOT NULL, sender INTEGER NOT NULL, receiver INTEGER NOT NULL,
  distance_m REAL NOT NULL, sinr_db REAL NOT NULL, delivered INTEGER NOT NULL);
CREATE INDEX IF NOT EXISTS packet_log_study ON packet_log(study_id);
CREATE TABLE IF NOT EXISTS prr (
  study_id TEXT NOT NULL, distance_lo_m REAL NOT NULL, distance_hi_m REAL NOT NULL, prr REAL NOT NULL,
  intended INTEGER NOT NULL, received INTEGER NOT NULL, PRIMARY KEY (study_id, distance_lo_m));
)sql";

Error db_error(const std::string& path, sqlite3* db, const std::string& what) {
  return Error{"SQLite file '" + path + "': " + what + ": " + (db ? sqlite3_errmsg(db) : "cannot open")};
}

Expected<Db> open_db(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK) return db_error(path, raw, "open");
  sqlite3_busy_timeout(raw, 10000);
  return db;
}

Status exec(const std::string& path, sqlite3* db, const char* sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    std::string m = msg ? msg : "?";
    sqlite3_free(msg);
    return Error{"SQLite file '" + path + "': " + m};
  }
  return ok_status();
}

Expected<Stmt> prepare(const std::string& path, sqlite3* db, const char* sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK) return db_error(path, db, "prepare");
  return Stmt(s);
}

}  // namespace

Status write_channel_study(const std::string& path, const ChannelStudyRecord& r) {
  AC_ASSIGN_OR_RETURN(const auto db, open_db(path));
  sqlite3* d = db.get();
  AC_TRY(exec(path, d, "PRAGMA journal_mode=WAL;"));
  AC_TRY(exec(path, d, kSchema));
  AC_TRY(exec(path, d, "BEGIN IMMEDIATE;"));
  const auto fail = [&](Error e) -> Status {
    (void)exec(path, d, "ROLLBACK;");  // the original error is the one to report
    return e;
  };
  for (const char* del : {"DELETE FROM packet_log WHERE study_id = ?1;", "DELETE FROM prr WHERE study_id = ?1;",
                          "DELETE FROM channel_studies WHERE study_id = ?1;"}) {
    auto s = prepare(path, d, del);
    if (!s) return fail(s.error());
    sqlite3_bind_text(s->get(), 1, r.study_id.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(s->get()) != SQLITE_DONE) return fail(db_error(path, d, "delete"));
  }
  {
    auto s = prepare(path, d, "INSERT INTO channel_studies(study_id, parameters, summary) VALUES (?1, ?2, ?3);");
    if (!s) return fail(s.error());
    sqlite3_bind_text(s->get(), 1, r.study_id.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s->get(), 2, r.parameters_json.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s->get(), 3, r.summary_json.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(s->get()) != SQLITE_DONE) return fail(db_error(path, d, "insert study"));
  }
  {
    auto s = prepare(path, d,
                     "INSERT INTO packet_log(study_id, packet, sender, receiver, distance_m, sinr_db, delivered) "
                     "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7);");
    if (!s) return fail(s.error());
    sqlite3_stmt* st = s->get();
    sqlite3_bind_text(st, 1, r.study_id.c_str(), -1, SQLITE_TRANSIENT);
    for (const auto& p : r.packets) {
      sqlite3_bind_int64(st, 2, p.packet);
      sqlite3_bind_int(st, 3, p.sender);
      sqlite3_bind_int(st, 4, p.receiver);
      sqlite3_bind_double(st, 5, p.distance_m);
      sqlite3_bind_double(st, 6, p.sinr_db);
      sqlite3_bind_int(st, 7, p.delivered ? 1 : 0);
      if (sqlite3_step(st) != SQLITE_DONE) return fail(db_error(path, d, "insert packet"));
      sqlite3_reset(st);
    }
  }
  {
    auto s = prepare(path, d,
                     "INSERT INTO prr(study_id, distance_lo_m, distance_hi_m, prr, intended, received) "
                     "VALUES (?1, ?2, ?3, ?4, ?5, ?6);");
    if (!s) return fail(s.error());
    sqlite3_stmt* st = s->get();
    sqlite3_bind_text(st, 1, r.study_id.c_str(), -1, SQLITE_TRANSIENT);
    for (const auto& b : r.prr) {
      sqlite3_bind_double(st, 2, b.distance_lo_m);
      sqlite3_bind_double(st, 3, b.distance_hi_m);
      sqlite3_bind_double(st, 4, b.prr);
      sqlite3_bind_int64(st, 5, b.intended);
      sqlite3_bind_int64(st, 6, b.received);
      if (sqlite3_step(st) != SQLITE_DONE) return fail(db_error(path, d, "insert prr"));
      sqlite3_reset(st);
    }
  }
  if (auto st = exec(path, d, "COMMIT;"); !st) return fail(st.error());
  return ok_status();
}

Expected<std::vector<ChannelPrrRow>> read_channel_prr(const std::string& path, const std::string& study_id) {
  AC_ASSIGN_OR_RETURN(const auto db, open_db(path));
  AC_ASSIGN_OR_RETURN(const auto s, prepare(path, db.get(),
                                            "SELECT distance_lo_m, distance_hi_m, prr, intended, received FROM prr "
                                            "WHERE study_id = ?1 ORDER BY distance_lo_m;"));
  sqlite3_bind_text(s.get(), 1, study_id.c_str(), -1, SQLITE_TRANSIENT);
  std::vector<ChannelPrrRow> out;
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    out.push_back({sqlite3_column_double(s.get(), 0), sqlite3_column_double(s.get(), 1),
                   sqlite3_column_double(s.get(), 2), sqlite3_column_int64(s.get(), 3), sqlite3_column_int64(s.get(), 4)});
  }
  if (rc != SQLITE_DONE) return db_error(path, db.get(), "read prr");
  return out;
}

}  // namespace autocast::results
