// `autocast export --db F --run ID --geojson out.geojson [--force]`: a stored run as geo-referenced
// GeoJSON (results/geojson.h). A run without a geo-referenced network is bad input: one line, exit 2.
// The output is checked before anything is read (never the database itself, never an SQLite file, an
// existing file only with --force) and written under a temporary name renamed into place.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <string>

#include "results/geojson.h"
#include "results/store.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace autocast::tools {
namespace {

struct ExportArgs {
  std::string db;
  std::string run;
  std::string geojson;
  bool force = false;
};

void cmd_export(const ExportArgs& a) {
  if (a.geojson.empty()) fail("export", "give --geojson OUT.geojson (the only export format so far)");
  if (auto st = check_output_path("--geojson", a.geojson, {a.db}, a.force ? Overwrite::kPlainFiles : Overwrite::kNever,
                                  "pass --force to replace it");
      !st)
    fail("export", st.error());
  auto store = take(results::Store::open(a.db, results::Store::Mode::kReadOnly));
  results::GeoRun run;
  run.run = take(store.load_run(a.run));
  for (auto& o : take(store.load_outcomes()))
    if (o.run.run_id == a.run) run.result = std::move(o.result);
  run.series = take(store.load_series(a.run));
  run.extras = take(store.load_extras(a.run));
  run.deliveries = take(store.load_deliveries(a.run));
  auto text = results::geojson(run);
  if (!text) fail("export", "run " + a.run + ": " + text.error().message);
  PendingFile tmp(a.geojson);
  {
    std::ofstream out(tmp.path(), std::ios::binary);
    out << *text;
    out.close();
    if (!out) fail("export", "cannot write '" + tmp.path() + "' (for '" + a.geojson + "'): " + std::strerror(errno), 1);
  }
  if (auto st = tmp.commit(); !st) fail("export", st.error(), 1);
  std::set<std::string> vehicles;
  for (const auto& s : run.series) vehicles.insert(s.actor);
  std::size_t shared = 0;
  for (const auto& d : run.deliveries) shared += d.delivered && d.x_m ? 1 : 0;
  std::printf("%s: %zu vehicle trajectories (%zu equipped), %zu RSUs, %zu delivered shared objects\n", a.geojson.c_str(),
              vehicles.size(), run.extras.equipped.size(), run.extras.rsus.size(), shared);
}

}  // namespace

void add_export_command(CLI::App& app) {
  static ExportArgs args;  // CLI11 binds options to storage that outlives parse()
  auto* cmd = app.add_subcommand("export", "Export a stored run (--geojson: WGS84 trajectories and RSUs for QGIS / geojson.io)");
  cmd->add_option("--db", args.db, "SQLite results file")->required();
  cmd->add_option("--run", args.run, "run id")->required();
  cmd->add_option("--geojson", args.geojson, "write GeoJSON here (a new file; an existing one only with --force)");
  cmd->add_flag("--force", args.force, "replace an existing --geojson file (never the database or another SQLite file)");
  cmd->callback([] { cmd_export(args); });
}

}  // namespace autocast::tools
