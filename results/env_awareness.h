// The environmental awareness ratio of a run (issue 14 item 4; the collective-perception metric of
// e.g. Günther et al., "Collective perception and decentralized congestion control in vehicular
// ad-hoc networks", IEEE VNC 2016): for each equipped vehicle at each sample, of the other vehicles
// within a radius, the share it knows, by its own sensors alone and with what it received (objects
// of the data plane, and the equipped senders of the control messages it heard, as CAMs count there);
// averaged over every (vehicle, sample) that had someone within the radius. Ground truth only.
#pragma once

#include <optional>
#include <set>
#include <vector>

namespace autocast::results {

struct AwarenessRatio {
  double radius_m = 100.0;
  double own = 0.0;          // mean share known from own sensors
  double combined = 0.0;     // mean share known from own sensors or received objects
  long long samples = 0;     // (vehicle, sample) pairs with someone within the radius
  bool operator==(const AwarenessRatio&) const = default;
};

struct PlacedVehicle {
  int id = 0;                // VehicleId value
  double x_m = 0.0, y_m = 0.0;
};

class EnvironmentAwareness {
 public:
  explicit EnvironmentAwareness(double radius_m = 100.0) : radius_m_(radius_m) {}
  // One observer at one sample: `everyone` is every vehicle in the world (the observer among them);
  // `own` and `received` are the vehicle ids its own tracks and its received objects stand for.
  void observe(const PlacedVehicle& observer, const std::vector<PlacedVehicle>& everyone, const std::set<int>& own,
               const std::set<int>& received);
  std::optional<AwarenessRatio> result() const;  // empty without a sample
  // Running sums (own share, combined share, samples), for per-interval figures by difference.
  struct Totals {
    double own = 0.0, combined = 0.0;
    long long samples = 0;
  };
  Totals totals() const { return {own_sum_, combined_sum_, samples_}; }

 private:
  double radius_m_;
  double own_sum_ = 0.0, combined_sum_ = 0.0;
  long long samples_ = 0;
};

}  // namespace autocast::results
