#include "radio_models/mac_kind.h"

#include <string>

namespace autocast::radio {

const char* mac_kind_name(MacKind m) {
  switch (m) {
    case MacKind::kTdma: return "tdma";
    case MacKind::kCsma: return "csma";
    case MacKind::kSps: return "sps";
  }
  return "?";
}

Expected<MacKind> parse_mac_kind(std::string_view s) {
  for (MacKind m : {MacKind::kTdma, MacKind::kCsma, MacKind::kSps})
    if (s == mac_kind_name(m)) return m;
  return Error{"MAC '" + std::string(s) + "': expected tdma, csma or sps"};
}

}  // namespace autocast::radio
