// The data-plane MAC schemes, as one enum for the run loop, the studies and the CLI.
#pragma once

#include <string_view>

#include "sim/core/status.h"

namespace autocast::radio {

enum class MacKind {
  kTdma,  // central TDMA in the RSU's frames (AutoCast)
  kCsma,  // 802.11p CSMA/CA
  kSps,   // LTE-V2X mode 4 sensing-based semi-persistent scheduling
};

const char* mac_kind_name(MacKind m);  // "tdma", "csma", "sps"
Expected<MacKind> parse_mac_kind(std::string_view s);

}  // namespace autocast::radio
