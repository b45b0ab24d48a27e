// The results store: one SQLite file per sweep (WAL mode), a schema_version table and ordered
// migrations, and one transaction per run so a killed process never leaves half a run behind.
// Reports, plots and regression read only from here. sqlite3.h stays inside store.cc.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "results/metrics.h"
#include "results/outcome.h"
#include "sim/core/digest.h"
#include "sim/core/status.h"

struct sqlite3;

namespace autocast::results {

enum class RunStatus { kOk, kFailed };
const char* run_status_name(RunStatus s);  // "ok", "failed"

// One row of `runs`: what was run and how it went.
struct RunRecord {
  std::string run_id;            // hash of the resolved configuration (the resume key)
  std::string scenario;
  std::string mode;              // none | single | autocast | oracle
  std::string params_json = "{}";  // resolved parameters, a JSON object (flat "radio.x" keys or nested)
  std::uint64_t seed = 0;        // stored as the int64 with the same bits
  std::string program_version;
  std::string build;             // the source the program was built from (autocast::build_source());
                                 // "" for runs stored before the store recorded it
  RunStatus status = RunStatus::kOk;
  std::string error;             // why a failed run failed; "" when ok
  double wall_s = 0.0;           // wall-clock duration of the run
  double sim_s = 0.0;            // simulated duration
  std::int64_t created = 0;      // insertion order, set by the store (ignored by write_run)
  std::vector<InputFile> inputs; // the files the run read and their digests (column inputs_json);
                                 // empty for runs stored before the store recorded them
  bool operator==(const RunRecord&) const = default;
};

// One scheduled (sender, object) of one frame (table `schedules`).
struct ScheduleRow {
  double t_s = 0.0;
  int frame = 0;
  std::string sender;
  std::int64_t object = 0;
  std::vector<std::string> receivers;  // stored as a JSON array
  double reward = 0.0;
  bool operator==(const ScheduleRow&) const = default;
};

// One per-receiver delivery decision of a transmitted object (table `deliveries`).
struct DeliveryRow {
  double t_s = 0.0;
  std::string sender;
  std::string receiver;
  std::int64_t object = 0;
  std::int64_t bytes = 0;
  bool delivered = false;
  std::optional<double> latency_ms;    // empty when not delivered
  std::optional<double> x_m, y_m;      // where the sender's track of the object was (map frame); empty before schema 9
  bool operator==(const DeliveryRow&) const = default;
};

// A fixed RSU of a run (table `rsus`), map frame.
struct RsuRow {
  std::string rsu;
  double x_m = 0.0;
  double y_m = 0.0;
  bool operator==(const RsuRow&) const = default;
};

// The network's geo reference (its <location>, table `geo`): map = projected + offset.
struct GeoReference {
  std::string proj;            // PROJ string, "!" when the network has none
  double offset_x_m = 0.0;     // netOffset
  double offset_y_m = 0.0;
  bool operator==(const GeoReference&) const = default;
};

// What a run stores beyond its series for export (tables `equipped`, `rsus`, `geo`).
struct RunExtras {
  std::vector<std::string> equipped;   // SUMO-driven vehicles that had LiDAR + radio
  std::vector<RsuRow> rsus;
  std::optional<GeoReference> geo;     // --sumocfg runs
  bool operator==(const RunExtras&) const = default;
};

// A run with its outcome (runs JOIN outcomes).
struct OutcomeRow {
  RunRecord run;
  RunResult result;
  bool operator==(const OutcomeRow&) const = default;
};

struct MergeStats {
  int inputs = 0;
  int runs_read = 0;        // rows of `runs` in all inputs
  int runs_written = 0;     // distinct run ids in the output after the merge
  int duplicates = 0;       // copies dropped: same outcome as the kept ok copy, or failed like the kept one
  int failed_replaced = 0;  // failed copies dropped for an ok copy of the same run id
  bool operator==(const MergeStats&) const = default;
};

struct MergeOptions {
  bool allow_mixed_builds = false;  // else the merged runs must all come from one build
};

class Store {
 public:
  enum class Mode {
    kCreate,         // create the file if missing (run, sweep, merge output)
    kExisting,       // the file must exist and be an autocast store; never created (runs, report)
    kReadOnly,       // as kExisting, for every reader (runs, report, regress, render, export, merge inputs):
                     // nothing is written, in the file or beside it (no -wal/-shm unless a non-empty -wal
                     // is already there), and a read-only folder reads; no migration, so schema versions
                     // 3 (before runs.build) .. latest are read, runs stored before a column with it empty
  };

  // Opens (and in kCreate mode creates) the store, switches to WAL and applies pending migrations.
  static Expected<Store> open(const std::string& path, Mode mode = Mode::kCreate);
  static int latest_schema_version();

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  const std::string& path() const { return path_; }
  Expected<int> schema_version() const;
  Expected<std::string> journal_mode() const;  // "wal" once open
  // Copies the write-ahead log into the database file and empties it (wal_checkpoint(TRUNCATE)).
  Status checkpoint();

  // Writes a run and everything about it in one transaction, replacing any earlier run with the
  // same run_id (a resumed sweep never duplicates). result is empty for a failed run.
  Status write_run(const RunRecord& run, const std::optional<RunResult>& result,
                   const std::vector<SeriesRow>& series = {},
                   const std::vector<ScheduleRow>& schedules = {},
                   const std::vector<DeliveryRow>& deliveries = {},
                   const RunExtras& extras = {});

  Expected<bool> has_run(const std::string& run_id) const;
  Expected<RunRecord> load_run(const std::string& run_id) const;     // Error names the id and file
  Expected<std::vector<RunRecord>> list_runs() const;                // in insertion order
  Expected<std::vector<OutcomeRow>> load_outcomes() const;           // runs that have an outcome
  Expected<std::vector<SeriesRow>> load_series(const std::string& run_id) const;  // by t_s, actor
  Expected<std::vector<ScheduleRow>> load_schedules(const std::string& run_id) const;
  Expected<std::vector<DeliveryRow>> load_deliveries(const std::string& run_id) const;
  Expected<RunExtras> load_extras(const std::string& run_id) const;

  // Copies the runs of the inputs (opened read-only, this program's schema version) into a new store
  // at out_path, which must not exist yet (the CLI merges into a temporary and renames it). A run id
  // held by several inputs is resolved by rule, never by input order: copies with the same status and
  // outcome (every outcome column, fingerprint included) are one run; an ok copy beats a failed one;
  // two ok copies with different outcomes are an Error naming both inputs; of failed copies the
  // first input's is kept. Runs of more than one build (runs.build, "" = unknown) are an Error
  // unless options.allow_mixed_builds. Everything is checked before out_path is created.
  static Expected<MergeStats> merge_into(const std::string& out_path, const std::vector<std::string>& inputs,
                                         const MergeOptions& options = {});

 private:
  Store(std::string path, sqlite3* db);
  void close();

  std::string path_;
  sqlite3* db_ = nullptr;
  bool has_build_column_ = true;        // false for a read-only store of schema version 3
  bool has_fingerprint_column_ = true;  // false for a read-only store older than version 5
  bool has_ssm_columns_ = true;         // false for a read-only store older than version 6
  bool has_delivery_position_ = true;   // false for a read-only store older than version 9
  bool has_inputs_column_ = true;       // false for a read-only store older than version 10
};

}  // namespace autocast::results
