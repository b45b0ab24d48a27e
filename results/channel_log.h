// Stores channel studies (autocast channel-study) in SQLite: one row per study in `channel_studies`
// (id = hash of the parameters, parameters as JSON), the per-packet log in `packet_log` and PRR vs
// distance in `prr`. One transaction per study; writing a study id again replaces its rows.
// Plain values only: sqlite3.h stays in channel_log.cc.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/core/status.h"

namespace autocast::results {

struct ChannelPacketRow {
  std::int64_t packet = 0;
  int sender = 0;
  int receiver = 0;
  double distance_m = 0.0;
  double sinr_db = 0.0;
  bool delivered = false;
  bool operator==(const ChannelPacketRow&) const = default;
};

struct ChannelPrrRow {
  double distance_lo_m = 0.0;  // bin [lo, hi)
  double distance_hi_m = 0.0;
  double prr = 0.0;
  std::int64_t intended = 0;
  std::int64_t received = 0;
  bool operator==(const ChannelPrrRow&) const = default;
};

struct ChannelStudyRecord {
  std::string study_id;         // hex hash of parameters_json
  std::string parameters_json;  // canonical JSON object of every study parameter
  std::string summary_json;     // vehicles, packets, CBR, latency
  std::vector<ChannelPacketRow> packets;
  std::vector<ChannelPrrRow> prr;
};

// Creates the tables if needed and writes the study in one transaction. Error names the file.
Status write_channel_study(const std::string& db_path, const ChannelStudyRecord& r);
// PRR rows of one study, ordered by distance (for plots and tests).
Expected<std::vector<ChannelPrrRow>> read_channel_prr(const std::string& db_path, const std::string& study_id);

}  // namespace autocast::results
