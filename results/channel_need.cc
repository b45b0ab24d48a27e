#include "results/channel_need.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

namespace autocast::results {
namespace {

// perception/types.h kBytesPerPoint: three float64 coordinates per point, as AutoCast sends them
// (results does not depend on perception; only used to turn bytes back into points for the table).
constexpr double kBytesPerPoint = 24.0;
constexpr const char* kEgo = "ego";
constexpr const char* kCollider = "collider";

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string sig3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string pad(const std::string& s, std::size_t w, bool left = true) {
  if (s.size() >= w) return s;
  return left ? s + std::string(w - s.size(), ' ') : std::string(w - s.size(), ' ') + s;
}
std::string share_ci(const CountShare& c) {
  return percent_with_interval(c.share, c.ci95, 0);
}
std::string load_name(double veh_per_h) { return veh_per_h > 0 ? num(veh_per_h) : std::string("none"); }

const ParamValue* find(const std::map<std::string, ParamValue>& p, const char* key) {
  const auto it = p.find(key);
  return it == p.end() ? nullptr : &it->second;
}

// The background load of a run: background_veh_per_h when the stream is on (600, the schema's default,
// when a stored run lacks the key), else 0.
double load_of(const std::map<std::string, ParamValue>& p) {
  const ParamValue* on = find(p, "background");
  if (!on || on->text != "true") return 0.0;
  const ParamValue* rate = find(p, "background_veh_per_h");
  return rate && rate->number ? *rate->number : 600.0;
}
std::string mac_of(const std::map<std::string, ParamValue>& p) {
  const ParamValue* m = find(p, "radio.mac");
  return m ? m->text : std::string("tdma");  // the schema's default
}
double number_or(const std::map<std::string, ParamValue>& p, const char* key, double fallback) {
  const ParamValue* v = find(p, key);
  return v && v->number ? *v->number : fallback;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

struct Counts {
  int runs = 0, crash = 0, near = 0, safe = 0;
  std::vector<double> loss, reward;
  void add(const RunResult& r) {
    ++runs;
    crash += r.outcome == Outcome::kCrash;
    near += r.outcome == Outcome::kNearMiss;
    safe += r.outcome == Outcome::kSafe;
    if (r.object_loss_rate) loss.push_back(*r.object_loss_rate);
    if (r.reward_ratio) reward.push_back(*r.reward_ratio);
  }
};

std::optional<double> mean(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

// Where a predicted rate falls against the measured knee (below, min]: "inside", "below" or "above".
std::string against(double rate, const ChannelNeed& n) {
  if (rate > n.min_rate_mbps) return "above";
  if (n.below_rate_mbps && rate <= *n.below_rate_mbps) return "below";
  return "inside";
}

}  // namespace

CountShare count_share(int k, int n) { return CountShare{k, n, n ? static_cast<double>(k) / n : 0.0, wilson_interval(k, n)}; }

std::vector<ChannelNeed> build_channel_need(const std::vector<OutcomeRow>& outcomes,
                                            const std::vector<std::map<std::string, ParamValue>>& params,
                                            const ChannelNeedOptions& options) {
  using GKey = std::tuple<std::string, std::string, double>;  // scenario, mac, load
  std::map<GKey, std::map<double, Counts>> groups;             // -> rate -> counts
  std::map<std::pair<std::string, double>, Counts> single;     // scenario, load
  for (std::size_t i = 0; i < outcomes.size() && i < params.size(); ++i) {
    const auto& row = outcomes[i];
    if (row.run.mode == options.reference_mode) {
      single[{row.run.scenario, load_of(params[i])}].add(row.result);
      continue;
    }
    if (row.run.mode != options.mode) continue;
    const ParamValue* rate = find(params[i], "radio.rate_mbps");
    if (!rate || !rate->number) continue;
    groups[{row.run.scenario, mac_of(params[i]), load_of(params[i])}][*rate->number].add(row.result);
  }
  std::vector<ChannelNeed> out;
  for (const auto& [key, by_rate] : groups) {
    if (by_rate.size() < 2) continue;
    ChannelNeed n;
    std::tie(n.scenario, n.mac, n.load_veh_per_h) = key;
    n.mode = options.mode;
    const Counts& ref = by_rate.rbegin()->second;
    n.reference_rate_mbps = by_rate.rbegin()->first;
    const Interval ref_safe = wilson_interval(ref.safe, ref.runs);
    const auto s = single.find({n.scenario, n.load_veh_per_h});
    if (s != single.end()) {
      n.single_runs = s->second.runs;
      n.single_crash = count_share(s->second.crash, s->second.runs);
      n.single_safe = count_share(s->second.safe, s->second.runs);
    }
    for (const auto& [rate, c] : by_rate) {
      KneeRate r;
      r.rate_mbps = rate;
      r.runs = c.runs;
      r.crash = count_share(c.crash, c.runs);
      r.near_miss = count_share(c.near, c.runs);
      r.safe = count_share(c.safe, c.runs);
      r.crash_p = fisher_greater(ref.crash, ref.runs, c.crash, c.runs);
      r.crash_above = r.crash_p <= options.alpha;
      // The interval's ends are computed: a share equal to an end (k = n gives high = 1 up to rounding) is inside.
      constexpr double kTol = 1e-9;
      r.safe_inside = r.safe.share >= ref_safe.low - kTol;
      r.safe_above = r.safe.share > ref_safe.high + kTol;
      if (s != single.end()) r.benefit_p = fisher_greater(c.crash, c.runs, s->second.crash, s->second.runs);
      r.object_loss_mean = mean(c.loss);
      r.reward_ratio_mean = mean(c.reward);
      n.rates.push_back(r);
    }
    // Walk down from the reference while each rate passes (and, for the benefit, while it is safer than Single).
    n.min_rate_mbps = n.reference_rate_mbps;
    std::size_t k = n.rates.size();
    while (k > 0 && n.rates[k - 1].passes()) n.min_rate_mbps = n.rates[--k].rate_mbps;
    if (k > 0) n.below_rate_mbps = n.rates[k - 1].rate_mbps;
    for (std::size_t b = n.rates.size(); b > 0 && n.rates[b - 1].benefit_p && *n.rates[b - 1].benefit_p <= options.alpha; --b)
      n.benefit_min_rate_mbps = n.rates[b - 1].rate_mbps;
    out.push_back(std::move(n));
  }
  return out;
}

std::optional<KneeRunBytes> knee_run_bytes(const OutcomeRow& run, const std::vector<ScheduleRow>& schedules,
                                           const std::vector<DeliveryRow>& deliveries,
                                           const std::vector<SeriesRow>& series, double inbox_lifetime_s,
                                           double match_m) {
  std::vector<const SeriesRow*> collider;
  for (const auto& s : series)
    if (s.actor == kCollider) collider.push_back(&s);
  std::sort(collider.begin(), collider.end(), [](const SeriesRow* a, const SeriesRow* b) { return a->t_s < b->t_s; });
  // The collider's recorded position nearest in time (series rows come every traffic step).
  const auto collider_at = [&](double t) -> const SeriesRow* {
    auto it = std::lower_bound(collider.begin(), collider.end(), t, [](const SeriesRow* a, double x) { return a->t_s < x; });
    const SeriesRow* best = nullptr;
    if (it != collider.end()) best = *it;
    if (it != collider.begin() && (!best || t - (*(it - 1))->t_s < best->t_s - t)) best = *(it - 1);
    return best && std::abs(best->t_s - t) <= 0.1 ? best : nullptr;
  };
  // What each transmitted (interval, sender, object) was: its bytes and, where recorded, where the
  // sender's track of it stood; and the ego's first delivery of it.
  using TKey = std::tuple<double, std::string, std::int64_t>;
  std::optional<std::int64_t> largest_delivered;
  std::optional<double> last_shared_s;
  struct Tx {
    std::int64_t bytes = 0;
    bool collider = false;
    std::optional<double> ego_latency_ms;
  };
  std::map<TKey, Tx> txs;
  for (const auto& d : deliveries) {
    Tx& tx = txs[{d.t_s, d.sender, d.object}];
    tx.bytes = d.bytes;
    if (d.x_m && d.y_m)
      if (const SeriesRow* c = collider_at(d.t_s); c && std::hypot(*d.x_m - c->x_m, *d.y_m - c->y_m) <= match_m) tx.collider = true;
    if (d.receiver == kEgo && d.delivered && d.latency_ms && !tx.ego_latency_ms) tx.ego_latency_ms = d.latency_ms;
    if (tx.collider && d.receiver == kEgo && d.delivered) {
      largest_delivered = std::max(largest_delivered.value_or(0), d.bytes);
      const double arrival = d.t_s + d.latency_ms.value_or(0.0) / 1e3;
      if (!run.result.aware_own_s || arrival <= *run.result.aware_own_s) last_shared_s = std::max(last_shared_s.value_or(arrival), arrival);
    }
  }
  const auto tx_of = [&](const ScheduleRow& s) -> const Tx* {
    const auto it = txs.find({s.t_s, s.sender, s.object});
    return it == txs.end() ? nullptr : &it->second;
  };
  const auto for_ego = [&](const ScheduleRow& s) {
    const Tx* tx = tx_of(s);
    return tx && tx->collider && std::find(s.receivers.begin(), s.receivers.end(), kEgo) != s.receivers.end();
  };
  const auto first = std::find_if(schedules.begin(), schedules.end(), for_ego);
  if (first == schedules.end()) return std::nullopt;
  KneeRunBytes b;
  b.run_id = run.run.run_id;
  b.need_s = first->t_s;
  b.bytes = tx_of(*first)->bytes;
  b.frame = first->frame;
  b.latency_ms = tx_of(*first)->ego_latency_ms;
  b.largest_delivered = largest_delivered;
  b.last_shared_s = last_shared_s;
  // Schedule rows of one interval are stored frame by frame in transmission order.
  for (auto it = schedules.begin(); it != schedules.end(); ++it) {
    if (it->t_s != first->t_s) continue;
    const Tx* tx = tx_of(*it);
    const std::int64_t bytes = tx ? tx->bytes : 0;
    b.interval_bytes += bytes;
    if (it < first) b.before_bytes += bytes;
  }
  const RunResult& r = run.result;
  std::optional<double> aware;
  for (const auto& t : {r.aware_own_s, r.aware_shared_s})
    if (t) aware = aware ? std::min(*aware, *t) : *t;
  if (aware && r.reaction_time_s && *r.reaction_time_s > 0) b.last_brake_s = *aware + *r.reaction_time_s;
  for (const auto& s : schedules)
    if (for_ego(s) && (!b.last_brake_s || s.t_s <= *b.last_brake_s)) {
      const std::int64_t bytes = tx_of(s)->bytes;
      b.min_bytes = b.min_bytes ? std::min(*b.min_bytes, bytes) : bytes;
      b.max_bytes = b.max_bytes ? std::max(*b.max_bytes, bytes) : bytes;
      b.last_bytes = bytes;
    }
  if (const auto own = r.aware_own_s)
    for (const auto& s : schedules)
      if (for_ego(s) && s.t_s <= *own && s.t_s >= *own - inbox_lifetime_s) {
        const std::int64_t bytes = tx_of(s)->bytes;
        b.bridge_bytes = b.bridge_bytes ? std::min(*b.bridge_bytes, bytes) : bytes;
      }
  return b;
}

Status explain_channel_need(const Store& store, const std::vector<OutcomeRow>& outcomes,
                            const std::vector<std::map<std::string, ParamValue>>& params, std::vector<ChannelNeed>& needs,
                            const ChannelNeedOptions& options) {
  for (ChannelNeed& n : needs) {
    KneeReason reason;
    std::vector<double> bytes, before, interval, latency, had, min_bytes, max_bytes, last_bytes, bridge;
    std::map<double, std::vector<double>> largest, blind;  // rate -> per run
    for (std::size_t i = 0; i < outcomes.size() && i < params.size(); ++i) {
      const auto& row = outcomes[i];
      const ParamValue* rate = find(params[i], "radio.rate_mbps");
      if (row.run.mode != options.mode || row.run.scenario != n.scenario || mac_of(params[i]) != n.mac ||
          load_of(params[i]) != n.load_veh_per_h || !rate || !rate->number)
        continue;
      AC_ASSIGN_OR_RETURN(auto schedules, store.load_schedules(row.run.run_id));
      AC_ASSIGN_OR_RETURN(auto deliveries, store.load_deliveries(row.run.run_id));
      AC_ASSIGN_OR_RETURN(auto series, store.load_series(row.run.run_id));
      const double lifetime = number_or(params[i], "fusion.inbox_lifetime_s", 1.5);
      const auto b = knee_run_bytes(row, schedules, deliveries, series, lifetime);
      if (b && b->largest_delivered) {
        largest[*rate->number].push_back(static_cast<double>(*b->largest_delivered));
        if (b->last_shared_s && row.result.aware_own_s) blind[*rate->number].push_back(*row.result.aware_own_s - *b->last_shared_s);
      }
      if (*rate->number != n.reference_rate_mbps) continue;
      ++reason.runs_total;
      reason.frames = static_cast<int>(number_or(params[i], "radio.frames", 4));
      reason.interval_s = number_or(params[i], "interval_ms", 100) / 1000.0;
      reason.inbox_lifetime_s = lifetime;
      if (!b) continue;
      if (b->bridge_bytes) bridge.push_back(static_cast<double>(*b->bridge_bytes));
      ++reason.runs;
      bytes.push_back(static_cast<double>(b->bytes));
      before.push_back(static_cast<double>(b->before_bytes));
      interval.push_back(static_cast<double>(b->interval_bytes));
      if (b->latency_ms) latency.push_back(*b->latency_ms);
      if (b->last_brake_s && *b->last_brake_s > b->need_s) had.push_back(*b->last_brake_s - b->need_s);
      min_bytes.push_back(static_cast<double>(b->min_bytes.value_or(b->bytes)));
      max_bytes.push_back(static_cast<double>(b->max_bytes.value_or(b->bytes)));
      last_bytes.push_back(static_cast<double>(b->last_bytes.value_or(b->bytes)));
      reason.per_run.push_back(*b);
    }
    for (KneeRate& r : n.rates) {
      const auto l = largest.find(r.rate_mbps);
      r.shared_runs = l == largest.end() ? 0 : static_cast<int>(l->second.size());
      if (l != largest.end()) r.largest_delivered_bytes = median(l->second);
      if (const auto bl = blind.find(r.rate_mbps); bl != blind.end() && !bl->second.empty()) r.blind_s = median(bl->second);
    }
    if (reason.runs == 0) {
      if (reason.runs_total > 0) n.reason = reason;
      continue;
    }
    reason.bytes = median(bytes);
    reason.points = reason.bytes / kBytesPerPoint;
    reason.before_bytes = median(before);
    reason.interval_bytes = median(interval);
    if (!latency.empty()) reason.latency_ms = median(latency);
    reason.min_bytes = median(min_bytes);
    reason.max_bytes = median(max_bytes);
    reason.last_bytes = median(last_bytes);
    if (!had.empty()) {
      reason.time_had_s = median(had);
      reason.alone_in_time_mbps = 8.0 * reason.bytes / *reason.time_had_s / 1e6;
      reason.with_before_in_time_mbps = 8.0 * (reason.before_bytes + reason.bytes) / *reason.time_had_s / 1e6;
    }
    // The scheduler places whole objects into frames of rate x interval / frames bytes (scheduler/problem.h).
    const auto fits = [&](double b) { return 8.0 * b * reason.frames / reason.interval_s / 1e6; };
    reason.fits_frame_mbps = fits(reason.min_bytes);
    reason.fits_frame_last_mbps = fits(reason.last_bytes);
    reason.fits_frame_max_mbps = fits(reason.max_bytes);
    if (!bridge.empty()) {
      reason.bridge_bytes = median(bridge);
      reason.fits_frame_bridge_mbps = fits(*reason.bridge_bytes);
    }
    n.reason = std::move(reason);
  }
  return ok_status();
}

std::string format_channel_need_text(const std::vector<ChannelNeed>& needs, double alpha) {
  if (needs.empty()) return "";
  std::ostringstream os;
  os << "\nChannel need per scenario x MAC x load: the smallest rate from which on (at every higher rate studied too) "
        "AutoCast's crash rate is not above the reference rate's (one-sided Fisher, alpha "
     << num(alpha) << ", uncorrected) and its safe share is not below the reference's 95% Wilson interval\n";
  os << pad("scenario", 12) << pad("mac", 6) << pad("load", 6) << pad("ref_mbps", 10, false) << pad("knee_in_mbps", 16, false)
     << pad("crash%@min", 16, false) << pad("safe%@min", 16, false) << pad("crash%@ref", 16, false)
     << pad("safe%@ref", 16, false) << pad("single_crash%", 16, false) << pad("benefit_from", 14, false) << "\n";
  for (const auto& n : needs) {
    const KneeRate* at_min = nullptr;
    for (const auto& r : n.rates)
      if (r.rate_mbps == n.min_rate_mbps) at_min = &r;
    const KneeRate& ref = n.rates.back();
    // Appended piecewise: GCC 12 reports "(" + std::string as an overlapping memcpy (-Wrestrict, bug 105329).
    std::string knee = "(";
    knee += n.below_rate_mbps ? num(*n.below_rate_mbps) : std::string("0");
    knee += ",";
    knee += num(n.min_rate_mbps);
    knee += "]";
    os << pad(n.scenario, 12) << pad(n.mac, 6) << pad(load_name(n.load_veh_per_h), 6) << pad(num(n.reference_rate_mbps), 10, false)
       << pad(knee, 16, false) << pad(share_ci(at_min->crash), 16, false) << pad(share_ci(at_min->safe), 16, false)
       << pad(share_ci(ref.crash), 16, false) << pad(share_ci(ref.safe), 16, false)
       << pad(n.single_crash ? share_ci(*n.single_crash) : std::string("-"), 16, false)
       << pad(n.benefit_min_rate_mbps ? num(*n.benefit_min_rate_mbps) : std::string("-"), 14, false) << "\n";
  }
  os << "(knee_in: (the failing rate below, the knee]; (0,x] = the lowest rate studied already passes. benefit_from: "
        "the smallest rate from which on AutoCast crashes significantly less than Single, '-' = nowhere or no Single runs)\n";
  os << "\nChannel need per rate (crash_p: one-sided Fisher against the reference rate; pass = crash not above and safe "
        "not below (+: above the interval); obj_loss, reward: means; shared: runs in which the ego received a cloud of the collider, largest_B the "
        "largest (median), blind_s the median time from the last one's arrival to the ego's own sighting)\n";
  os << pad("scenario", 12) << pad("mac", 6) << pad("load", 6) << pad("rate_mbps", 10, false) << pad("runs", 6, false)
     << pad("crash% [ci]", 14, false) << pad("crash_p", 9, false) << pad("near% [ci]", 14, false) << pad("safe% [ci]", 14, false)
     << pad("pass", 6, false) << pad("obj_loss", 10, false) << pad("reward", 8, false) << pad("shared", 8, false)
     << pad("largest_B", 11, false) << pad("blind_s", 9, false) << "\n";
  for (const auto& n : needs)
    for (const auto& r : n.rates)
      os << pad(n.scenario, 12) << pad(n.mac, 6) << pad(load_name(n.load_veh_per_h), 6) << pad(num(r.rate_mbps), 10, false)
         << pad(std::to_string(r.runs), 6, false) << pad(share_ci(r.crash), 14, false) << pad(fixed(r.crash_p, 3), 9, false)
         << pad(share_ci(r.near_miss), 14, false) << pad(share_ci(r.safe), 14, false) << pad(std::string(r.passes() ? "yes" : "no") + (r.safe_above ? "+" : ""), 6, false)
         << pad(r.object_loss_mean ? fixed(*r.object_loss_mean, 3) : "-", 10, false)
         << pad(r.reward_ratio_mean ? fixed(*r.reward_ratio_mean, 3) : "-", 8, false)
         << pad(std::to_string(r.shared_runs), 8, false)
         << pad(r.largest_delivered_bytes ? fixed(*r.largest_delivered_bytes, 0) : "-", 11, false)
         << pad(r.blind_s ? fixed(*r.blind_s, 2) : "-", 9, false) << "\n";
  bool any_reason = false;
  for (const auto& n : needs) any_reason = any_reason || n.reason;
  if (!any_reason) return os.str();
  os << "\nWhy there: the collider's cloud when the RSU first scheduled it for the ego, at the reference rate (medians over "
        "its runs), and the rates those bytes need\n";
  os << pad("scenario", 12) << pad("mac", 6) << pad("load", 6) << pad("runs", 7, false) << pad("cloud_B", 9, false)
     << pad("points", 8, false) << pad("before_B", 10, false) << pad("min/bridge/max_B", 19, false) << pad("had_s", 8, false)
     << pad("in_time", 12, false) << pad("+before", 12, false) << pad("fit_min", 12, false) << pad("fit_bridge", 12, false)
     << pad("fit_max", 12, false) << pad("knee_in_mbps", 16, false) << "\n";
  for (const auto& n : needs) {
    if (!n.reason) continue;
    const KneeReason& r = *n.reason;
    // Appended piecewise: GCC 12 reports "(" + std::string as an overlapping memcpy (-Wrestrict, bug 105329).
    std::string knee = "(";
    knee += n.below_rate_mbps ? num(*n.below_rate_mbps) : std::string("0");
    knee += ",";
    knee += num(n.min_rate_mbps);
    knee += "]";
    const std::string runs = std::to_string(r.runs) + "/" + std::to_string(r.runs_total);
    os << pad(n.scenario, 12) << pad(n.mac, 6) << pad(load_name(n.load_veh_per_h), 6) << pad(runs, 7, false);
    if (r.runs == 0) {
      os << "  the collider's cloud was never scheduled for the ego\n";
      continue;
    }
    const auto rate = [&](const std::optional<double>& v) { return v ? sig3(*v) + " " + against(*v, n).substr(0, 1) : std::string("-"); };
    os << pad(fixed(r.bytes, 0), 9, false) << pad(fixed(r.points, 0), 8, false) << pad(fixed(r.before_bytes, 0), 10, false)
       << pad(fixed(r.min_bytes, 0) + "/" + (r.bridge_bytes ? fixed(*r.bridge_bytes, 0) : "-") + "/" + fixed(r.max_bytes, 0), 19, false)
       << pad(r.time_had_s ? fixed(*r.time_had_s, 2) : "-", 8, false) << pad(rate(r.alone_in_time_mbps), 12, false)
       << pad(rate(r.with_before_in_time_mbps), 12, false) << pad(rate(r.fits_frame_mbps), 12, false)
       << pad(rate(r.fits_frame_bridge_mbps), 12, false) << pad(rate(r.fits_frame_max_mbps), 12, false) << pad(knee, 16, false)
       << "\n";
  }
  os << "(rates in Mbps. in_time: the first cloud alone within the time the ego had, first need to its last moment to "
        "brake; +before: with what the schedule put ahead of it; fit_min / fit_bridge / fit_max: the smallest cloud up to "
        "that moment, the smallest in the inbox lifetime before the ego's own sighting (the bridge: without it the shared "
        "track expires first) and the largest fit one scheduler frame of rate x interval / frames bytes; the letter says "
        "where that rate lies against knee_in: b below, i inside, a above)\n";
  return os.str();
}

std::string channel_need_json(const std::vector<ChannelNeed>& needs, double alpha) {
  nlohmann::json rows = nlohmann::json::array();
  const auto cs = [](const CountShare& c) {
    return nlohmann::json{{"k", c.k}, {"n", c.n}, {"share", c.share}, {"ci95_low", c.ci95.low}, {"ci95_high", c.ci95.high}};
  };
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  for (const auto& n : needs) {
    nlohmann::json o = {{"scenario", n.scenario},
                        {"mode", n.mode},
                        {"mac", n.mac},
                        {"load_veh_per_h", n.load_veh_per_h},
                        {"reference_rate_mbps", n.reference_rate_mbps},
                        {"min_rate_mbps", n.min_rate_mbps},
                        {"below_rate_mbps", opt(n.below_rate_mbps)},
                        {"knee_below_grid", !n.below_rate_mbps.has_value()},
                        {"benefit_min_rate_mbps", opt(n.benefit_min_rate_mbps)},
                        {"alpha", alpha},
                        {"test", "one-sided Fisher exact (crash rate above the reference rate's), uncorrected; safe share "
                                 "not below the reference's 95% Wilson interval"}};
    for (const auto& r : n.rates) {
      nlohmann::json p = {{"rate_mbps", r.rate_mbps}, {"runs", r.runs},           {"crash", cs(r.crash)},
                          {"near_miss", cs(r.near_miss)}, {"safe", cs(r.safe)},   {"crash_p", r.crash_p},
                          {"crash_above", r.crash_above}, {"safe_inside", r.safe_inside}, {"safe_above", r.safe_above},
                          {"passes", r.passes()},
                          {"benefit_p", opt(r.benefit_p)}, {"object_loss_mean", opt(r.object_loss_mean)},
                          {"reward_ratio_mean", opt(r.reward_ratio_mean)}, {"shared_runs", r.shared_runs},
                          {"largest_delivered_bytes", opt(r.largest_delivered_bytes)}, {"blind_s", opt(r.blind_s)}};
      if (r.rate_mbps == n.min_rate_mbps) o["at_min_rate"] = p;
      if (r.rate_mbps == n.reference_rate_mbps) o["at_reference"] = p;
      o["rates"].push_back(std::move(p));
    }
    o["single"] = n.single_crash ? nlohmann::json{{"runs", n.single_runs}, {"crash", cs(*n.single_crash)}, {"safe", cs(*n.single_safe)}}
                                 : nlohmann::json(nullptr);
    if (n.reason) {
      const KneeReason& r = *n.reason;
      nlohmann::json why = {{"runs", r.runs}, {"runs_total", r.runs_total}};
      if (r.runs > 0) {
        why.update({{"cloud_bytes", r.bytes},
                    {"cloud_points", r.points},
                    {"before_bytes", r.before_bytes},
                    {"interval_bytes", r.interval_bytes},
                    {"min_cloud_bytes", r.min_bytes},
                    {"last_cloud_bytes", r.last_bytes},
                    {"max_cloud_bytes", r.max_bytes},
                    {"latency_ms", opt(r.latency_ms)},
                    {"time_had_s", opt(r.time_had_s)},
                    {"frames", r.frames},
                    {"interval_s", r.interval_s},
                    {"alone_in_time_mbps", opt(r.alone_in_time_mbps)},
                    {"with_before_in_time_mbps", opt(r.with_before_in_time_mbps)},
                    {"fits_frame_mbps", r.fits_frame_mbps},
                    {"fits_frame_vs_knee", against(r.fits_frame_mbps, n)},
                    {"fits_frame_last_mbps", r.fits_frame_last_mbps},
                    {"fits_frame_last_vs_knee", against(r.fits_frame_last_mbps, n)},
                    {"fits_frame_max_mbps", r.fits_frame_max_mbps},
                    {"fits_frame_max_vs_knee", against(r.fits_frame_max_mbps, n)},
                    {"bridge_cloud_bytes", opt(r.bridge_bytes)},
                    {"inbox_lifetime_s", r.inbox_lifetime_s},
                    {"fits_frame_bridge_mbps", opt(r.fits_frame_bridge_mbps)}});
        if (r.fits_frame_bridge_mbps) why["fits_frame_bridge_vs_knee"] = against(*r.fits_frame_bridge_mbps, n);
        if (r.alone_in_time_mbps) why["alone_in_time_vs_knee"] = against(*r.alone_in_time_mbps, n);
        if (r.with_before_in_time_mbps) why["with_before_in_time_vs_knee"] = against(*r.with_before_in_time_mbps, n);
        nlohmann::json per = nlohmann::json::array();
        for (const auto& b : r.per_run)
          per.push_back({{"run_id", b.run_id}, {"need_s", b.need_s}, {"bytes", b.bytes}, {"frame", b.frame},
                         {"before_bytes", b.before_bytes}, {"interval_bytes", b.interval_bytes}, {"latency_ms", opt(b.latency_ms)},
                         {"last_brake_s", opt(b.last_brake_s)},
                         {"min_bytes", b.min_bytes ? nlohmann::json(*b.min_bytes) : nlohmann::json(nullptr)},
                         {"last_bytes", b.last_bytes ? nlohmann::json(*b.last_bytes) : nlohmann::json(nullptr)},
                         {"max_bytes", b.max_bytes ? nlohmann::json(*b.max_bytes) : nlohmann::json(nullptr)},
                         {"largest_delivered", b.largest_delivered ? nlohmann::json(*b.largest_delivered) : nlohmann::json(nullptr)},
                         {"last_shared_s", opt(b.last_shared_s)},
                         {"bridge_bytes", b.bridge_bytes ? nlohmann::json(*b.bridge_bytes) : nlohmann::json(nullptr)}});
        why["per_run"] = std::move(per);
      }
      o["reason"] = std::move(why);
    }
    rows.push_back(std::move(o));
  }
  return rows.dump();
}

std::string channel_need_csv(const std::vector<ChannelNeed>& needs) {
  std::ostringstream os;
  os << "scenario,mode,mac,load_veh_per_h,rate_mbps,runs,crash,crash_share,crash_ci95_low,crash_ci95_high,near_miss,"
        "near_miss_share,near_miss_ci95_low,near_miss_ci95_high,safe,safe_share,safe_ci95_low,safe_ci95_high,crash_p,"
        "passes,min_rate_mbps,single_crash_share,single_crash_ci95_low,single_crash_ci95_high\n";
  for (const auto& n : needs)
    for (const auto& r : n.rates) {
      os << n.scenario << ',' << n.mode << ',' << n.mac << ',' << num(n.load_veh_per_h) << ',' << num(r.rate_mbps) << ',' << r.runs;
      for (const CountShare* c : {&r.crash, &r.near_miss, &r.safe})
        os << ',' << c->k << ',' << fixed(c->share, 6) << ',' << fixed(c->ci95.low, 6) << ',' << fixed(c->ci95.high, 6);
      os << ',' << fixed(r.crash_p, 6) << ',' << (r.passes() ? 1 : 0) << ',' << num(n.min_rate_mbps) << ',';
      if (n.single_crash)
        os << fixed(n.single_crash->share, 6) << ',' << fixed(n.single_crash->ci95.low, 6) << ',' << fixed(n.single_crash->ci95.high, 6);
      else
        os << ",,";
      os << '\n';
    }
  return os.str();
}

}  // namespace autocast::results
