#include "sim/cpm.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "perception/fusion.h"
#include "sim/cooperation_impl.h"
#include "sim/core/rng.h"
#include "sim/modes.h"

namespace autocast::sim {

// ---------------------------------------------------------------------------------------------------
// Generation rules: TS 103 324 V2.1.1 clause 6.1.2 (TR 103 562 V2.1.1 clause 6.1.2 proposed them).
// A perceived object is included when it is new, or since its last inclusion it moved more than
// 4 m, changed its speed by more than 0.5 m/s or its heading by more than 4 degrees, or 1 s passed;
// an object of class person or animal when it is new or was not included for 500 ms.
// The sensor information container is added when it was not sent for 1000 ms.

bool is_person(const perception::Track& t, const CpmRules& rules) {
  return t.box.length_m <= rules.person_max_size_m && t.box.width_m <= rules.person_max_size_m;
}

namespace {

constexpr double kPi = std::numbers::pi;
// Below this speed a track's heading is its box's (perception::TrackerConfig::heading_min_speed_mps),
// which has no front: headings are compared modulo 180 degrees there, or a box that flips would be
// re-sent every check.
constexpr double kBoxHeadingSpeedMps = 1.0;

double heading_change_rad(double a, double b, bool modulo_half_turn) {
  const double period = modulo_half_turn ? kPi : 2 * kPi;
  double d = std::fmod(std::abs(a - b), period);
  return std::min(d, period - d);
}

}  // namespace

CpmSelection select_for_cpm(const std::vector<perception::Track>& tracks, Time now, const CpmRules& rules, const CpmSenderState& state) {
  CpmSelection sel;
  sel.sensor_info = state.last_sensor_info.ns < 0 || now - state.last_sensor_info >= rules.sensor_info_period;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const perception::Track& t = tracks[i];
    const auto it = state.last.find(t.id.value);
    if (it == state.last.end()) {  // first detected
      sel.objects.push_back(i);
      continue;
    }
    const CpmObjectMemory& m = it->second;
    const Time gap = now - m.included;
    bool include = false;
    if (is_person(t, rules)) {
      include = gap >= rules.person_max_gap;
    } else {
      const double speed = t.velocity_mps.norm();
      const bool box_heading = speed < kBoxHeadingSpeedMps && m.speed_mps < kBoxHeadingSpeedMps;
      include = gap >= rules.max_gap || (t.box.center - m.position).norm() > rules.position_m ||
                std::abs(speed - m.speed_mps) > rules.speed_mps ||
                heading_change_rad(t.heading_rad, m.heading_rad, box_heading) > rules.heading_deg * kPi / 180.0;
    }
    if (include) sel.objects.push_back(i);
  }
  return sel;
}

void commit_cpm(const std::vector<perception::Track>& tracks, const std::vector<std::size_t>& sent, bool sensor_info, Time now,
                CpmSenderState& state) {
  for (std::size_t i : sent) {
    const perception::Track& t = tracks[i];
    state.last[t.id.value] = CpmObjectMemory{t.box.center, t.velocity_mps.norm(), t.heading_rad, now};
  }
  if (sensor_info) state.last_sensor_info = now;
}

void forget_lost(const std::vector<perception::Track>& tracks, CpmSenderState& state) {
  std::set<int> live;
  for (const auto& t : tracks) live.insert(t.id.value);
  std::erase_if(state.last, [&](const auto& kv) { return !live.contains(kv.first); });
}

// ---------------------------------------------------------------------------------------------------
// Size: the CPM of TS 103 324 V2.1.1 Annex A (module CPM-PDU-Descriptions and the container modules),
// data elements of TS 102 894-2 V2.1.1 (ETSI-ITS-CDD), encoded with ASN.1 unaligned PER (X.691):
// a constrained integer takes ceil(log2(ub - lb + 1)) bits, an extensible SEQUENCE one bit plus one
// per OPTIONAL component, SEQUENCE SIZE(lb..ub, ...) OF one bit plus ceil(log2(ub - lb + 1)), a
// CHOICE ceil(log2(alternatives)), and an open type (each WrappedCpmContainer's containerData) its
// value padded to whole octets after a length determinant of one octet (below 128) or two.
//
//   ItsPduHeader: protocolVersion 8 + messageId 8 + stationId 32                               =  48
//   CpmPayload: extension bit                                                                  =   1
//   ManagementContainer: ext + 2 optional bits 3, referenceTime (TimestampIts, 0..2^42-1) 42,
//     referencePosition: latitude 31, longitude 32, PosConfidenceEllipse 12 + 12 + 12,
//     altitude 20 + confidence (16 values) 4 = 123; segmentationInfo (totalMsgNo, thisMsgNo: 1..8) 3 + 3
//                                                                                              = 168 (+6)
//   WrappedCpmContainers: ext + SIZE(1..8) 3                                                   =   4
//   each container: containerId (1..16) 4 + length + content in octets
//     OriginatingVehicleContainer: ext + 3 optional 4, orientationAngle Wgs84Angle 12 + 7     =  23
//     SensorInformationContainer: ext + SIZE(1..128) 7, one SensorInformation (a LiDAR without
//       perception region): ext + 2 optional 3, sensorId 8, sensorType (0..31) 5, shadowingApplies 1
//                                                                                              =  25
//     PerceivedObjectContainer: ext 1, numberOfPerceivedObjects 8, PerceivedObjects ext + SIZE(0..255) 9,
//       then per PerceivedObject (kCpmObjectBits): ext + 14 optional 15, objectId 16,
//       measurementDeltaTime (-2048..2047) 12, position: z optional 1 + x, y (CartesianCoordinateLarge
//       18 + CoordinateConfidence 12) = 61, velocity: CHOICE 1 + VelocityCartesian (z optional 1 +
//       x, y (VelocityComponentValue 15 + SpeedConfidence 7)) = 46, angles: 2 optional + zAngle
//       (CartesianAngleValue 12 + AngleConfidence 7) = 21, objectDimensionX and Y (value 8 +
//       confidence 5) = 26, objectAge (0..2047) 11                                            = 208
// The complete encoding is padded to whole octets.

namespace {

constexpr int kHeaderBits = 48;
constexpr int kPayloadExtensionBits = 1;
constexpr int kManagementBits = 168;
constexpr int kSegmentationInfoBits = 6;
constexpr int kContainerListBits = 4;
constexpr int kContainerIdBits = 4;
constexpr int kOriginatingVehicleBits = 23;
constexpr int kSensorInformationBits = 25;
constexpr int kPerceivedObjectContainerBits = 18;  // before the objects

int octets(int bits) { return std::max(1, (bits + 7) / 8); }

// containerId, then the content as an open type (length determinant in octets, then the octets).
int wrapped_bits(int content_bits) {
  const int n = octets(content_bits);
  return kContainerIdBits + (n < 128 ? 8 : 16) + 8 * n;
}

}  // namespace

int cpm_bits(const CpmLayout& l) {
  int bits = kHeaderBits + kPayloadExtensionBits + kManagementBits + (l.segmented ? kSegmentationInfoBits : 0) + kContainerListBits;
  bits += wrapped_bits(kOriginatingVehicleBits);  // in every CPM of a vehicle
  if (l.sensor_info) bits += wrapped_bits(kSensorInformationBits);
  if (l.objects > 0) bits += wrapped_bits(kPerceivedObjectContainerBits + kCpmObjectBits * l.objects);
  return bits;
}

int cpm_bytes(const CpmLayout& l) { return (cpm_bits(l) + 7) / 8; }

std::vector<CpmLayout> segment_cpm(int objects, bool sensor_info, int mtu_bytes) {
  if (cpm_bytes({objects, sensor_info, false}) <= mtu_bytes) return {CpmLayout{objects, sensor_info, false}};
  constexpr int kMaxSegments = 8;  // MessageSegmentationInfo: totalMsgNo and thisMsgNo are 1..8
  std::vector<CpmLayout> out;
  int left = objects;
  for (int s = 0; s < kMaxSegments && left > 0; ++s) {
    const bool info = sensor_info && s == 0;
    int n = 0;  // as many objects as fit this segment
    while (n < left && cpm_bytes({n + 1, info, true}) <= mtu_bytes) ++n;
    if (n == 0) break;
    out.push_back({n, info, true});
    left -= n;
  }
  return out;
}

CpmRules cpm_rules(const scenarios::RunConfig& c) {
  CpmRules r;
  r.check_period = Time::from_seconds(c.cpm.check_ms / 1e3);
  r.position_m = c.cpm.position_m;
  r.speed_mps = c.cpm.speed_mps;
  r.heading_deg = c.cpm.heading_deg;
  r.max_gap = Time::from_seconds(c.cpm.max_gap_ms / 1e3);
  r.person_max_gap = Time::from_seconds(c.cpm.person_max_gap_ms / 1e3);
  r.sensor_info_period = Time::from_seconds(c.cpm.sensor_info_ms / 1e3);
  return r;
}

// ---------------------------------------------------------------------------------------------------
// The mode.

namespace {

// A received perceived object as the receiver's fusion takes it: its box outline (points every
// 0.2 m along the sides, at mid-body height) in the sender's sensor frame, its velocity, the
// sender's measurement time. Fusion fits the same box to them; no point cloud went on air.
perception::SharedObject received_object(const perception::Track& t, VehicleId sender, const Eigen::Isometry3d& sender_pose,
                                         Time measured) {
  constexpr double kStepM = 0.2, kHeightM = 0.75;
  std::vector<Eigen::Vector3f> world;
  const auto c = t.box.corners();
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Eigen::Vector2d a = c[k], b = c[(k + 1) % c.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kStepM)));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
      world.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(kHeightM));
    }
  }
  perception::SharedObject s;
  s.sender = sender;
  s.source_id = t.id;
  s.capture_time = measured;
  s.sender_pose = sender_pose;
  s.points_sender = perception::transform_points(world, Eigen::Isometry3d::Identity(), sender_pose);
  s.velocity_mps = t.velocity_mps;
  s.payload_bytes = kCpmObjectBits / 8;
  return s;
}

// Whether the object, moved on by its velocity over `age`, is the receiver's own body: it overlaps
// it, or its centre is within `gate_m` of the receiver's (fusion.duplicate_gate_m, as fusion's own test).
bool is_self(const perception::Track& t, Time age, const OrientedBox2& own, double gate_m) {
  OrientedBox2 box = t.box;
  box.center += t.velocity_mps * age.seconds();
  return (box.center - own.center).norm() < gate_m || boxes_intersect(box, own);
}

class CpmMode final : public CooperationMode {
 public:
  explicit CpmMode(const scenarios::RunConfig& c) : rules_(cpm_rules(c)), config_(c.cpm), seed_(c.run.seed) {}
  bool fuses() const override { return true; }
  bool shares() const override { return false; }  // AutoCast's planes do not run
  std::optional<std::string> data_plane_mac() const override { return config_.mac; }
  void fill(results::RunResult& r) const override { r.cpm = figures_; }

  Status interval(Cooperation::Impl& m, Time now) override {
    Fleet& fleet = m.fleet;
    if (states_.size() < fleet.size()) states_.resize(fleet.size());
    const Time interval = m.config.run.decision_interval;
    // One packet per segment; the data plane reads its size from a problem object of its own.
    scheduler::SchedulingProblem problem;
    std::vector<Packet> packets;
    struct Segment {
      SensorSlot sender;
      std::vector<std::size_t> tracks;  // indices into the sender's shared tracks
    };
    std::vector<Segment> segments;
    long long objects_sent = 0;  // this interval's, over every CPM's segments
    DomainProblem channel;  // every present vehicle is on the one channel
    for (std::size_t k = 0; k < fleet.size(); ++k) {
      const SensorSlot slot{static_cast<int>(k)};
      const FleetVehicle& v = fleet[slot];
      if (!v.present) continue;
      channel.domain.push_back(slot);
      figures_.vehicle_seconds += interval.seconds();
      CpmSenderState& st = states_[k];
      if (st.holder != v.id) st = CpmSenderState{v.id, {}, Time{-1}, Time{-1}};
      const std::vector<perception::Track>& tracks = m.misbehaviour.shared_tracks(fleet, slot);
      forget_lost(tracks, st);
      if (st.next_check.ns >= 0 && now < st.next_check) continue;
      st.next_check = now + rules_.check_period;
      const CpmSelection sel = select_for_cpm(tracks, now, rules_, st);
      if (!sel.generate()) continue;
      const std::vector<CpmLayout> layout = segment_cpm(static_cast<int>(sel.objects.size()), sel.sensor_info, config_.mtu_bytes);
      if (layout.empty()) continue;
      // Each vehicle's checks keep one offset into the interval (its own clock); below 90 % of the
      // interval so that its segments can end within it (the data plane drops what does not).
      const Time offset = Time::from_seconds(RngStream(seed_, "cpm.phase", static_cast<std::uint64_t>(v.id.value)).uniform(0.0, 0.9) *
                                             interval.seconds());
      std::size_t next = 0;
      for (const CpmLayout& seg : layout) {
        Segment s{slot, {}};
        for (int i = 0; i < seg.objects; ++i) s.tracks.push_back(sel.objects[next++]);
        const std::int64_t bytes = cpm_bytes(seg) + config_.overhead_bytes;
        problem.objects.push_back({0, ObjectId{static_cast<std::int32_t>(problem.objects.size())}, bytes, {}});
        packets.push_back({0, static_cast<int>(problem.objects.size()) - 1, fleet.node_of(slot).value, offset, offset, offset});
        segments.push_back(std::move(s));
        ++figures_.segments;
        figures_.bytes += bytes;
      }
      const std::vector<std::size_t> sent(sel.objects.begin(), sel.objects.begin() + static_cast<std::ptrdiff_t>(next));
      commit_cpm(tracks, sent, sel.sensor_info, now, st);
      ++figures_.messages;
      figures_.objects += static_cast<std::int64_t>(next);
      objects_sent += static_cast<long long>(next);
      if (sel.sensor_info) ++figures_.with_sensor_info;
      if (figures_.objects_histogram.size() <= next) figures_.objects_histogram.resize(next + 1, 0);
      ++figures_.objects_histogram[next];
    }
    if (packets.empty()) return ok_status();
    AC_ASSIGN_OR_RETURN(const std::vector<Reception> receptions, m.data_plane->transmit(*m.medium, packets, problem));
    channel.problem = std::move(problem);
    m.figures.observe_channel(fleet, *m.medium, m.data_plane->last_on_air(), channel, objects_sent, receptions);
    for (const Reception& r : receptions) {
      const std::optional<SensorSlot> receiver = fleet.slot_of(RadioNode{r.receiver_node});
      if (!receiver) continue;
      const Segment& seg = segments[static_cast<std::size_t>(r.packet)];
      const FleetVehicle& sender = fleet[seg.sender];
      const std::vector<perception::Track>& tracks = m.misbehaviour.shared_tracks(fleet, seg.sender);
      const bool logged = fleet[*receiver].actor.has_value();  // the rows name what reached the actors
      for (std::size_t i : seg.tracks) {
        const perception::Track& t = tracks[i];
        // A receiver knows where it is: an object that is its own body (predicted to now) is itself.
        if (is_self(t, now + r.end - sender.captured, fleet[*receiver].state.box(), m.config.cooperation.duplicate_gate_m)) continue;
        if (logged) {
          results::DeliveryRow d{now.seconds(), sender.name, fleet[*receiver].name, t.id.value, kCpmObjectBits / 8, r.delivered, {}, {}, {}};
          d.x_m = t.box.center.x();
          d.y_m = t.box.center.y();
          if (r.delivered) d.latency_ms = r.end.seconds() * 1e3;
          m.log.delivery_rows.push_back(std::move(d));
        }
        if (!r.delivered) continue;
        m.figures.add_age((now + r.end - sender.captured).seconds() * 1e3);
        fleet[*receiver].inbox[{seg.sender.value, t.id.value}] = received_object(t, sender.id, sender.sensor_pose, sender.captured);
      }
    }
    return ok_status();
  }

 private:
  CpmRules rules_;
  scenarios::CpmConfig config_;
  std::uint64_t seed_;
  std::vector<CpmSenderState> states_;  // by slot
  results::CpmFigures figures_;
};

}  // namespace

std::unique_ptr<CooperationMode> make_cpm_mode(const scenarios::RunConfig& config, const ScenarioPlan&) {
  return std::make_unique<CpmMode>(config);
}

}  // namespace autocast::sim
