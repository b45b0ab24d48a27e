#include "results/fingerprint.h"

#include <cstdio>

#include "sim/core/rng.h"

namespace autocast::results {

std::string fingerprint(const std::vector<SeriesRow>& series, const std::vector<DeliveryRow>& deliveries) {
  std::string text;
  char line[256];
  for (const SeriesRow& r : series) {
    std::snprintf(line, sizeof line, "s %.3f %s %.4f %.4f %.4f %.3f\n", r.t_s, r.actor.c_str(), r.x_m, r.y_m, r.heading_rad,
                  r.speed_mps);
    text += line;
  }
  for (const DeliveryRow& d : deliveries) {
    std::snprintf(line, sizeof line, "d %.3f %s %s %lld %lld %d\n", d.t_s, d.sender.c_str(), d.receiver.c_str(),
                  static_cast<long long>(d.object), static_cast<long long>(d.bytes), d.delivered ? 1 : 0);
    text += line;
  }
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(text)),
                static_cast<unsigned long long>(fnv1a64("autocast-fingerprint\n" + text)));
  return hex;
}

}  // namespace autocast::results
