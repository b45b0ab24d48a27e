// ETSI collective perception (CPM) as a cooperation mode (`--set mode=cpm`): the European standard's
// answer beside AutoCast. Every equipped vehicle runs the Collective Perception Service of ETSI TS 103 324
// V2.1.1 (2023), analysed in TR 103 562 V2.1.1 (2019): it checks every T_GenCpm which of its tracked
// objects the standard's inclusion rules select, sizes the message as its ASN.1 UPER encoding would be
// (TS 103 324 Annex A; ETSI TS 102 894-2 V2.1.1 for the common data elements), segments it above the
// MTU, and broadcasts the segments through the run's data-plane MAC (cpm.mac: 802.11p CSMA/CA by
// default, SPS available) and PHY (radio.per_model). Receivers put each received object (its box,
// velocity and measurement time) into their inbox, which the ego fuses as in the other modes.
//
// The rules and the size are plain functions below (tested in sim/test/cpm_test.cc without SUMO);
// the mode (make_cpm_mode) runs them on the hub's fleet, medium and data plane.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "scenarios/run_config.h"
#include "sim/actor_plan.h"
#include "sim/core/time.h"

namespace autocast::sim {

class CooperationMode;

// The generation rules' constants: TS 103 324 V2.1.1 clause 6.1.2 (CPM generation frequency and the
// perceived-object inclusion management), as TR 103 562 V2.1.1 clause 6.1 proposed them. The
// thresholds are the RunConfig's cpm.* keys (scenarios/params.cc) with these defaults.
struct CpmRules {
  Time check_period = Time::from_ms(100);        // T_GenCpm: how often the rules are checked
  double position_m = 4.0;                       // an object moved more than this since its last inclusion
  double speed_mps = 0.5;                        // ... or its speed changed by more than this
  double heading_deg = 4.0;                      // ... or its heading by more than this
  Time max_gap = Time::from_ms(1000);            // ... or this long passed (T_GenCpmMax)
  Time person_max_gap = Time::from_ms(500);      // persons and animals: only new, or this long passed
  Time sensor_info_period = Time::from_ms(1000); // the sensor information container, at most this often
  // We have no object classifier: a track whose box is at most this long and wide is a person.
  double person_max_size_m = 1.2;
  bool operator==(const CpmRules&) const = default;
};

// An object as the rules last included it.
struct CpmObjectMemory {
  Eigen::Vector2d position{0, 0};
  double speed_mps = 0.0;
  double heading_rad = 0.0;
  Time included{};
  bool operator==(const CpmObjectMemory&) const = default;
};

// One sender's rule state: what it included last, per object (its own track id).
struct CpmSenderState {
  VehicleId holder;                              // whose state it is (a reused slot starts afresh)
  std::map<int, CpmObjectMemory> last;           // by track id
  Time last_sensor_info{-1};                     // negative: never sent
  Time next_check{-1};                           // negative: at the first interval
};

// One check at `now`: which tracks (indices, in track order) the rules select, and whether the sensor
// information container is due. Pure: commit() records what was actually sent.
struct CpmSelection {
  std::vector<std::size_t> objects;
  bool sensor_info = false;
  // A CPM is generated when it has something to carry (objects or the sensor information container).
  bool generate() const { return !objects.empty() || sensor_info; }
};
CpmSelection select_for_cpm(const std::vector<perception::Track>& tracks, Time now, const CpmRules& rules, const CpmSenderState& state);
bool is_person(const perception::Track& track, const CpmRules& rules);
// The sender sent these tracks (indices) and, when sensor_info, the sensor information container at `now`.
void commit_cpm(const std::vector<perception::Track>& tracks, const std::vector<std::size_t>& sent, bool sensor_info, Time now,
                CpmSenderState& state);
// Tracks that are gone are forgotten (track ids are never reused: a track lost and found again is new).
void forget_lost(const std::vector<perception::Track>& tracks, CpmSenderState& state);

// What one CPM (or one segment of it) holds, for its size.
struct CpmLayout {
  int objects = 0;           // perceived objects
  bool sensor_info = false;  // the sensor information container (one LiDAR)
  bool segmented = false;    // the management container carries segmentationInfo
  bool operator==(const CpmLayout&) const = default;
};
// Size of one PerceivedObject as we fill it (objectId, measurementDeltaTime, x/y position, cartesian
// velocity, z angle, length and width, objectAge), UPER bits.
inline constexpr int kCpmObjectBits = 208;
// The UPER encoding's length of a CPM with this layout (see cpm.cc for the field widths), bits and octets.
int cpm_bits(const CpmLayout& layout);
int cpm_bytes(const CpmLayout& layout);
// TS 103 324 clause 6.1.4 (segmentation): a CPM larger than mtu_bytes is split into at most 8
// segments (thisMsgNo is 1..8), each with the management and originating-vehicle containers and as
// many objects as fit; the sensor information container goes in the first. Objects that do not fit in
// 8 segments wait for the next check. Empty when not even one object fits one segment.
std::vector<CpmLayout> segment_cpm(int objects, bool sensor_info, int mtu_bytes);

// The mode's factory (registered in sim/modes.cc).
std::unique_ptr<CooperationMode> make_cpm_mode(const scenarios::RunConfig& config, const ScenarioPlan& plan);
CpmRules cpm_rules(const scenarios::RunConfig& config);

}  // namespace autocast::sim
