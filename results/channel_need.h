// How much channel a cooperation mode needs (issue 34): per scenario x MAC x background load, the
// smallest data-plane rate from which on AutoCast's outcomes are those of its highest studied rate
// (the knee), with the intervals it rests on, Single's outcomes as the reference, and the reason: the
// bytes of the collider's cloud the ego needed, what the schedule sent before it, and the rates those
// bytes need, read from the runs' schedules, deliveries and actor series in the store.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "results/params.h"
#include "results/stats.h"
#include "results/store.h"

namespace autocast::results {

// One class's count with its 95% Wilson interval.
struct CountShare {
  int k = 0;
  int n = 0;
  double share = 0.0;
  Interval ci95;
  bool operator==(const CountShare&) const = default;
};
CountShare count_share(int k, int n);

// The outcomes of one studied rate of a (scenario, MAC, load) group, pooled over its configurations
// (deltas, speeds) and repetitions, against the group's reference (its highest rate).
struct KneeRate {
  double rate_mbps = 0.0;
  int runs = 0;
  CountShare crash, near_miss, safe;
  double crash_p = 1.0;      // one-sided Fisher: is the crash rate above the reference's? (fisher_greater)
  bool crash_above = false;  // crash_p <= alpha
  // Safe share not below the reference safe share's Wilson interval. Above it counts as inside: a rate
  // that does better than the reference does not need more channel (safe_above says so).
  bool safe_inside = true;
  bool safe_above = false;
  bool passes() const { return !crash_above && safe_inside; }
  // One-sided Fisher: Single's crash rate above this rate's (AutoCast still safer than Single); empty
  // without Single runs of the group's scenario and load.
  std::optional<double> benefit_p;
  // Means over the runs that have them: scheduled (object, receiver) pairs the channel lost (what a
  // MAC loses to collisions, half duplex, reservations) and delivered over requested reward (what the
  // rate leaves out of the schedule).
  std::optional<double> object_loss_mean, reward_ratio_mean;
  // From the store (explain_channel_need): runs in which the ego received a cloud of the collider; the
  // median of the largest such cloud; and the median time the ego was blind to the collider: from the
  // arrival of its last shared cloud before its own sensors saw it to that moment (runs with both).
  int shared_runs = 0;
  std::optional<double> largest_delivered_bytes;
  std::optional<double> blind_s;
  bool operator==(const KneeRate&) const = default;
};

// Per run at the reference rate: the collider's cloud when the RSU first scheduled it for the ego (the
// first time the ego needed it), from the store's schedules, deliveries and series.
struct KneeRunBytes {
  std::string run_id;
  double need_s = 0.0;              // first interval the collider's cloud was scheduled for the ego
  std::int64_t bytes = 0;           // that cloud (points x bytes per point)
  int frame = 0;                    // its frame in that interval
  std::int64_t before_bytes = 0;    // what the schedule put ahead of it in that interval
  std::int64_t interval_bytes = 0;  // everything that interval's schedule sent
  std::optional<double> latency_ms;           // its first delivery to the ego: end of reception from the interval start
  std::optional<double> last_brake_s;         // first awareness + reaction time (reaction time > 0 only)
  // The collider clouds scheduled for the ego up to last_brake_s (all of them without it): the
  // smallest, the largest, and the last one (the cloud the ego had when it had to decide).
  std::optional<std::int64_t> min_bytes, max_bytes, last_bytes;
  // What reached the ego: the largest collider cloud delivered, and when (interval + latency) the last
  // one arrived before its own sensors saw the collider (before the run's end when they never did).
  std::optional<std::int64_t> largest_delivered;
  std::optional<double> last_shared_s;
  // The smallest collider cloud scheduled for the ego in the inbox lifetime before its own sensors saw
  // the collider: the cloud that must get through so that the shared track has not expired by then.
  std::optional<std::int64_t> bridge_bytes;
  bool operator==(const KneeRunBytes&) const = default;
};

// The reason for a knee: medians over the reference runs that scheduled the collider for the ego, and
// the rates those bytes need.
struct KneeReason {
  int runs = 0;                      // reference runs with the collider scheduled for the ego
  int runs_total = 0;                // reference runs
  double bytes = 0.0;                // median first cloud
  double points = 0.0;               // bytes / 24 (perception's bytes per point, perception/types.h)
  double before_bytes = 0.0;         // median bytes ahead of it in its interval
  double interval_bytes = 0.0;       // median bytes that interval's schedule sent
  std::optional<double> latency_ms;  // median first-delivery latency at the reference rate
  std::optional<double> time_had_s;  // median last_brake_s - need_s
  double min_bytes = 0.0;            // median smallest cloud scheduled up to the last braking moment
  double max_bytes = 0.0;            // median largest
  double last_bytes = 0.0;           // median last one before it
  std::optional<double> bridge_bytes;  // median KneeRunBytes::bridge_bytes
  double inbox_lifetime_s = 1.5;     // fusion.inbox_lifetime_s
  int frames = 4;                    // radio.frames
  double interval_s = 0.1;           // interval_ms / 1000
  // Rates: the first cloud alone within the time the ego had; with what the schedule sent before it;
  // the smallest rate at which a cloud fits one scheduler frame (rate x interval / frames bytes), below
  // which the scheduler can never place it: the smallest cloud, the last one before the braking
  // moment, the largest.
  std::optional<double> alone_in_time_mbps;
  std::optional<double> with_before_in_time_mbps;
  double fits_frame_mbps = 0.0;       // the smallest cloud
  double fits_frame_last_mbps = 0.0;  // the last cloud before the braking moment
  double fits_frame_max_mbps = 0.0;   // the largest
  std::optional<double> fits_frame_bridge_mbps;  // the bridge cloud: no blind gap longer than the inbox lifetime
  std::vector<KneeRunBytes> per_run;
  bool operator==(const KneeReason&) const = default;
};

struct ChannelNeed {
  std::string scenario;
  std::string mode;                  // the mode studied (autocast)
  std::string mac;                   // radio.mac
  double load_veh_per_h = 0.0;       // background_veh_per_h; 0 = no background stream
  double reference_rate_mbps = 0.0;  // the highest rate studied
  std::vector<KneeRate> rates;       // ascending; the last is the reference
  // The smallest studied rate that passes, as every higher one does (monotone: a lucky low rate below
  // failing higher ones is no knee). The reference passes by definition, so it always exists.
  double min_rate_mbps = 0.0;
  // The studied rate just below min_rate_mbps (it fails): the knee lies in (below, min_rate]. Empty
  // when min_rate_mbps is the lowest rate studied: the grid does not reach the knee.
  std::optional<double> below_rate_mbps;
  // The smallest studied rate from which on AutoCast's crash rate is significantly below Single's;
  // empty without Single runs or when even the reference is not.
  std::optional<double> benefit_min_rate_mbps;
  std::optional<CountShare> single_crash, single_safe;  // Single in the same scenario and load
  int single_runs = 0;
  std::optional<KneeReason> reason;  // explain_channel_need
  bool operator==(const ChannelNeed&) const = default;
};

struct ChannelNeedOptions {
  double alpha = 0.05;               // one-sided level of each Fisher test (not corrected: see docs/studies.md)
  std::string mode = "autocast";
  std::string reference_mode = "single";
};

// Groups with at least two studied rates, sorted by scenario, MAC, load. params[i] belongs to outcomes[i].
std::vector<ChannelNeed> build_channel_need(const std::vector<OutcomeRow>& outcomes,
                                            const std::vector<std::map<std::string, ParamValue>>& params,
                                            const ChannelNeedOptions& options = {});

// The bytes of one run (its schedules, deliveries and series): empty when the collider's cloud was never
// scheduled for the ego. Ego and collider are the scenario actors "ego" and "collider"; a delivered
// object is the collider's when the sender's track centre lies within match_m of the collider's
// position at that time.
std::optional<KneeRunBytes> knee_run_bytes(const OutcomeRow& run, const std::vector<ScheduleRow>& schedules,
                                           const std::vector<DeliveryRow>& deliveries,
                                           const std::vector<SeriesRow>& series, double inbox_lifetime_s = 1.5,
                                           double match_m = 4.0);

// Fills each need's reason from the store's runs at its reference rate.
Status explain_channel_need(const Store& store, const std::vector<OutcomeRow>& outcomes,
                            const std::vector<std::map<std::string, ParamValue>>& params, std::vector<ChannelNeed>& needs,
                            const ChannelNeedOptions& options = {});

// The text table, the channel_need JSON array, and the CSV of every rate point (the figure's input).
std::string format_channel_need_text(const std::vector<ChannelNeed>& needs, double alpha);
std::string channel_need_json(const std::vector<ChannelNeed>& needs, double alpha);
std::string channel_need_csv(const std::vector<ChannelNeed>& needs);

}  // namespace autocast::results
