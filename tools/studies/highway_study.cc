#include "tools/studies/highway_study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <sstream>

#include "radio_models/csma_mac.h"
#include "radio_models/data_plane_mac.h"
#include "radio_models/phy.h"
#include "radio_models/sps_mac.h"
#include "radio_models/tdma_mac.h"
#include "sim/core/event_queue.h"

namespace autocast::radio {
namespace {

const char* density_name(VehicleDensity d) { return d == VehicleDensity::kLow ? "low" : d == VehicleDensity::kMedium ? "medium" : "high"; }

Expected<double> parse_double(std::string_view key, std::string_view v) {
  std::string s(v);
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(x))
    return Error{"--set " + std::string(key) + "=" + s + ": expected a number"};
  return x;
}
Expected<long long> parse_int(std::string_view key, std::string_view v) {
  long long x = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc() || p != v.data() + v.size())
    return Error{"--set " + std::string(key) + "=" + std::string(v) + ": expected an integer"};
  return x;
}
Expected<bool> parse_bool(std::string_view key, std::string_view v) {
  if (v == "true" || v == "1" || v == "on") return true;
  if (v == "false" || v == "0" || v == "off") return false;
  return Error{"--set " + std::string(key) + "=" + std::string(v) + ": expected true or false"};
}
std::string fmt(double x) {
  std::ostringstream os;
  os.precision(12);
  os << x;
  return os.str();
}

struct Key {
  std::function<Status(HighwayStudyConfig&, std::string_view, std::string_view)> set;
  std::function<std::string(const HighwayStudyConfig&)> get;
};

template <class T>
Key dbl(T HighwayStudyConfig::*m, double lo, bool lo_open) {
  return {[m, lo, lo_open](HighwayStudyConfig& c, std::string_view k, std::string_view v) -> Status {
            AC_ASSIGN_OR_RETURN(const double x, parse_double(k, v));
            if (lo_open ? !(x > lo) : !(x >= lo))
              return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected a value " +
                           (lo_open ? "> " : ">= ") + fmt(lo)};
            c.*m = x;
            return ok_status();
          },
          [m](const HighwayStudyConfig& c) { return fmt(c.*m); }};
}
Key integer(int HighwayStudyConfig::*m, long long lo, long long hi) {
  return {[m, lo, hi](HighwayStudyConfig& c, std::string_view k, std::string_view v) -> Status {
            AC_ASSIGN_OR_RETURN(const long long x, parse_int(k, v));
            if (x < lo || x > hi)
              return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected an integer in [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "]"};
            c.*m = static_cast<int>(x);
            return ok_status();
          },
          [m](const HighwayStudyConfig& c) { return std::to_string(c.*m); }};
}
Key boolean(bool HighwayStudyConfig::*m) {
  return {[m](HighwayStudyConfig& c, std::string_view k, std::string_view v) -> Status {
            AC_ASSIGN_OR_RETURN(const bool x, parse_bool(k, v));
            c.*m = x;
            return ok_status();
          },
          [m](const HighwayStudyConfig& c) { return std::string(c.*m ? "true" : "false"); }};
}

const std::map<std::string, Key, std::less<>>& keys() {
  using C = HighwayStudyConfig;
  static const std::map<std::string, Key, std::less<>> k = {
      {"length_m", dbl(&C::length_m, 0.0, true)},
      {"lanes", integer(&C::lanes, 1, 64)},
      {"lane_width_m", dbl(&C::lane_width_m, 0.0, true)},
      {"density_veh_per_km", dbl(&C::density_veh_per_km, 0.0, true)},
      {"speed_mps", dbl(&C::speed_mps, 0.0, false)},
      {"tx_power_dbm", dbl(&C::tx_power_dbm, -1e9, true)},
      {"packet_bytes", integer(&C::packet_bytes, 1, 65535)},
      {"rate_hz", dbl(&C::rate_hz, 0.0, true)},
      {"mcs", integer(&C::mcs, -1000000, 1000000)},  // range depends on the MAC: checked in run
      {"mac", {[](C& c, std::string_view k, std::string_view v) -> Status {
                 auto m = parse_mac_kind(v);
                 if (!m) return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected sps, csma or tdma"};
                 c.mac = *m;
                 return ok_status();
               },
               [](const C& c) { return std::string(mac_kind_name(c.mac)); }}},
      {"duration_s", dbl(&C::duration_s, 0.0, true)},
      {"warmup_s", dbl(&C::warmup_s, 0.0, false)},
      {"seed", {[](C& c, std::string_view k, std::string_view v) -> Status {
                  AC_ASSIGN_OR_RETURN(const long long x, parse_int(k, v));
                  if (x < 0) return Error{"--set seed=" + std::string(v) + ": expected an integer >= 0"};
                  c.seed = static_cast<std::uint64_t>(x);
                  return ok_status();
                },
                [](const C& c) { return std::to_string(c.seed); }}},
      {"pathloss", {[](C& c, std::string_view, std::string_view v) -> Status {
                      auto m = parse_pathloss_model(v);
                      if (!m) return Error{"--set pathloss: " + m.error().message};
                      c.pathloss = *m;
                      return ok_status();
                    },
                    [](const C& c) { return std::string(pathloss_model_name(c.pathloss)); }}},
      {"link_state", {[](C& c, std::string_view k, std::string_view v) -> Status {
                        if (v == "probability") c.probabilistic_state = true;
                        else if (v == "los") c.probabilistic_state = false;
                        else return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected probability or los"};
                        return ok_status();
                      },
                      [](const C& c) { return std::string(c.probabilistic_state ? "probability" : "los"); }}},
      {"los_density", {[](C& c, std::string_view k, std::string_view v) -> Status {
                         if (v == "low") c.los_density = VehicleDensity::kLow;
                         else if (v == "medium") c.los_density = VehicleDensity::kMedium;
                         else if (v == "high") c.los_density = VehicleDensity::kHigh;
                         else return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected low, medium or high"};
                         return ok_status();
                       },
                       [](const C& c) { return std::string(density_name(c.los_density)); }}},
      {"shadowing", boolean(&C::shadowing)},
      {"rayleigh_fading", boolean(&C::rayleigh_fading)},
      {"freq_ghz", dbl(&C::freq_ghz, 0.0, true)},
      {"b1_environment_height_m", dbl(&C::b1_environment_height_m, 0.0, false)},
      {"b1_free_space_floor", boolean(&C::b1_free_space_floor)},
      {"antenna_height_m", dbl(&C::antenna_height_m, 0.0, true)},
      {"noise_figure_db", dbl(&C::noise_figure_db, 0.0, false)},
      {"antenna_gain_dbi", dbl(&C::antenna_gain_dbi, -1e9, true)},
      {"bandwidth_mhz", dbl(&C::bandwidth_mhz, 0.0, true)},
      {"subchannel_size_prb", integer(&C::subchannel_size_prb, 1, 100)},
      {"threshold_per", {[](C& c, std::string_view k, std::string_view v) -> Status {
                           AC_ASSIGN_OR_RETURN(const bool x, parse_bool(k, v));
                           if (x) c.per_model = PerChoice::kThreshold;
                           else if (c.per_model == PerChoice::kThreshold) c.per_model = PerChoice::kLogistic;
                           return ok_status();
                         },
                         [](const C& c) { return std::string(c.per_model == PerChoice::kThreshold ? "true" : "false"); }}},
      {"per_model", {[](C& c, std::string_view k, std::string_view v) -> Status {
                       if (v == "logistic") c.per_model = PerChoice::kLogistic;
                       else if (v == "threshold") c.per_model = PerChoice::kThreshold;
                       else if (v == "goubet") c.per_model = PerChoice::kGoubet;
                       else if (v == "auto") c.per_model = PerChoice::kAuto;
                       else return Error{"--set " + std::string(k) + "=" + std::string(v) + ": expected logistic, threshold, goubet or auto"};
                       return ok_status();
                     },
                     [](const C& c) {
                       return std::string(c.per_model == PerChoice::kLogistic ? "logistic"
                                          : c.per_model == PerChoice::kThreshold ? "threshold"
                                          : c.per_model == PerChoice::kGoubet    ? "goubet" : "auto");
                     }}},
      {"csma_receiver_lock", boolean(&C::csma_receiver_lock)},
      {"csma_per_over_segments", boolean(&C::csma_per_over_segments)},
      {"rx_sensitivity_dbm", dbl(&C::rx_sensitivity_dbm, -1e9, true)},
      {"keep_probability", dbl(&C::keep_probability, 0.0, false)},
      {"rsrp_threshold_dbm", dbl(&C::rsrp_threshold_dbm, -1e9, true)},
      {"bin_m", dbl(&C::bin_m, 0.0, true)},
      {"max_distance_m", dbl(&C::max_distance_m, 0.0, true)},
      {"log_packets", boolean(&C::log_packets)},
  };
  return k;
}

}  // namespace

std::vector<std::string> study_keys() {
  std::vector<std::string> out;
  for (const auto& [k, v] : keys()) out.push_back(k);
  return out;
}

Status apply_setting(HighwayStudyConfig& c, std::string_view kv) {
  const auto eq = kv.find('=');
  if (eq == std::string_view::npos || eq == 0)
    return Error{"--set '" + std::string(kv) + "': expected key=value"};
  const std::string_view k = kv.substr(0, eq), v = kv.substr(eq + 1);
  const auto it = keys().find(k);
  if (it == keys().end()) {
    std::string all;
    for (const auto& name : study_keys()) {
      if (!all.empty()) all.append(", ");
      all.append(name);
    }
    return Error{"--set: unknown key '" + std::string(k) + "' (known: " + all + ")"};
  }
  return it->second.set(c, k, v);
}

std::vector<std::pair<std::string, std::string>> study_parameters(const HighwayStudyConfig& c) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, key] : keys()) out.emplace_back(k, key.get(c));
  return out;
}

Expected<HighwayStudyResult> run_highway_study(const HighwayStudyConfig& config) {
  HighwayStudyConfig c = config;
  if (c.per_model == PerChoice::kAuto) {  // the scenario path's rule (radio.per_model = auto)
    AC_ASSIGN_OR_RETURN(const MacEntry* entry, find_mac(mac_kind_name(c.mac)));
    c.per_model = entry->auto_per == AutoPer::kGoubet80211p ? PerChoice::kGoubet : PerChoice::kLogistic;
  }
  if (c.warmup_s >= c.duration_s)
    return Error{"warmup_s = " + fmt(c.warmup_s) + " must be below duration_s = " + fmt(c.duration_s)};
  const int n = static_cast<int>(std::lround(c.density_veh_per_km * c.length_m / 1000.0));
  if (n < 2) return Error{"density_veh_per_km * length_m gives " + std::to_string(n) + " vehicles; need at least 2"};
  if (n > 5000) return Error{"density_veh_per_km * length_m gives " + std::to_string(n) + " vehicles; at most 5000"};

  MediumConfig mc;
  mc.model = c.pathloss;
  mc.pathloss.freq_ghz = c.freq_ghz;
  mc.pathloss.tx_antenna_height_m = mc.pathloss.rx_antenna_height_m = c.antenna_height_m;
  mc.pathloss.b1_environment_height_m = c.b1_environment_height_m;
  mc.pathloss.b1_free_space_floor = c.b1_free_space_floor;
  AC_TRY(validate(mc.pathloss));
  mc.state_source = c.probabilistic_state ? LinkStateSource::kProbability : LinkStateSource::kAlwaysLos;
  mc.environment = LosEnvironment::kHighway;
  mc.density = c.los_density;
  mc.shadowing = c.shadowing;
  mc.rayleigh_fading = c.rayleigh_fading;
  mc.tx_gain_dbi = mc.rx_gain_dbi = c.antenna_gain_dbi;
  mc.noise_figure_db = c.noise_figure_db;
  mc.wrap_x_m = c.length_m;
  mc.rx_sensitivity_dbm = c.rx_sensitivity_dbm;
  mc.seed = c.seed;
  Medium medium(n, mc);

  // Placement: uniform along the ring, lanes in turn; the first half of the lanes drive +x.
  RngStream place(c.seed, "study.placement");
  std::vector<Eigen::Vector3d> pos(static_cast<std::size_t>(n));
  std::vector<double> dir(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const int lane = v % c.lanes;
    pos[v] = {place.uniform(0.0, c.length_m), (lane + 0.5) * c.lane_width_m, c.antenna_height_m};
    dir[v] = lane < (c.lanes + 1) / 2 ? 1.0 : -1.0;
  }
  EventQueue q;
  const Time until = Time::from_seconds(c.duration_s);
  const Time warm = Time::from_seconds(c.warmup_s);
  medium.update_links(pos);
  // Positions and links advance every 100 ms (the decision interval).
  if (c.speed_mps > 0.0) {
    for (Time t = Time::from_ms(100); t < until; t += Time::from_ms(100)) {
      q.schedule(t, -1, [&] {
        for (int v = 0; v < n; ++v) {
          pos[v].x() = std::fmod(pos[v].x() + dir[v] * c.speed_mps * 0.1 + c.length_m, c.length_m);
        }
        medium.update_links(pos);
      });
    }
  }

  HighwayStudyResult res;
  res.vehicles = n;
  PrrCurve prr(c.bin_m, c.max_distance_m);
  std::vector<double> latency;
  std::int64_t packets = 0;
  std::int64_t last_tx = -1;
  RxSink sink = [&](const RxOutcome& o) {
    if (o.generated < warm) return;
    if (o.tx_id != last_tx) {  // outcomes of one transmission arrive together
      last_tx = o.tx_id;
      ++packets;
      latency.push_back((o.end - o.generated).seconds() * 1e3);
    }
    if (o.distance_m > c.max_distance_m) return;
    prr.add(o.distance_m, o.delivered);
    if (c.log_packets) res.log.push_back(o);
  };

  const double period_s = 1.0 / c.rate_hz;
  std::unique_ptr<SpsMac> sps;
  std::unique_ptr<CsmaMac> csma;
  std::unique_ptr<TdmaMac> tdma;
  std::vector<double> cbr_samples;
  std::vector<Time> busy_at_warm;

  if (c.mac == MacKind::kSps) {
    const double rri = 1000.0 / c.rate_hz;
    if (std::abs(rri - std::round(rri)) > 1e-9 || !(rri == 20.0 || rri == 50.0 || rri == 100.0))
      return Error{"--set rate_hz=" + fmt(c.rate_hz) + ": SB-SPS supports 10, 20 or 50 Hz (RRI 100, 50, 20 ms)"};
    SpsParams sp;
    sp.phy.bandwidth_mhz = c.bandwidth_mhz;
    sp.phy.subchannel_size_prb = c.subchannel_size_prb;
    sp.phy.mcs = c.mcs;
    sp.packet_bytes = c.packet_bytes;
    sp.tx_power_dbm = c.tx_power_dbm;
    sp.rri_ms = static_cast<int>(std::lround(rri));
    sp.t2_ms = sp.rri_ms;
    // Reselection counter ranges per RRI (channel.md §3: [5,15] @100 ms; [10,30] @50, [25,75] @20 [memory]).
    sp.rc_min = sp.rri_ms == 100 ? 5 : sp.rri_ms == 50 ? 10 : 25;
    sp.rc_max = 3 * sp.rc_min;
    sp.keep_probability = c.keep_probability;
    sp.rsrp_threshold_dbm = c.rsrp_threshold_dbm;
    AC_ASSIGN_OR_RETURN(const SpsParams checked, SpsMac::checked(sp));
    const int l = lte_subchannels_needed(c.packet_bytes, sp.phy).value();
    if (c.per_model == PerChoice::kGoubet) return Error{"--set per_model=goubet: an 802.11p FER table, for mac=csma only"};
    AC_ASSIGN_OR_RETURN(const PerModel per,
                        c.per_model == PerChoice::kThreshold
                            ? PerModel::threshold_lte(c.packet_bytes, l * sp.phy.subchannel_size_prb - sp.phy.pscch_prb)
                            : PerModel::logistic(RadioTech::kLteV2x, c.mcs));
    RngStream ph(c.seed, "study.phase");
    std::vector<int> phase(static_cast<std::size_t>(n));
    for (auto& p : phase) p = static_cast<int>(ph.uniform_int(0, sp.rri_ms - 1));
    sps = std::make_unique<SpsMac>(medium, q, checked, per, phase, sink);
    res.subchannels_per_packet = sps->subchannels_per_packet();
    sps->start(until);
    for (Time t = warm + Time::from_ms(100); t <= until; t += Time::from_ms(100)) {
      q.schedule(t, kPriorityMac + 1, [&, t] {
        for (int v = 0; v < n; ++v) cbr_samples.push_back(sps->channel_busy_ratio(v, t.ns / Time::from_ms(1).ns));
      });
    }
  } else if (c.mac == MacKind::kCsma) {
    auto mode = ieee80211p_mode(c.mcs);
    if (!mode) return Error{"--set mcs: " + mode.error().message};
    AC_ASSIGN_OR_RETURN(const PerModel per,
                        c.per_model == PerChoice::kThreshold ? PerModel::threshold_80211p(c.mcs)
                        : c.per_model == PerChoice::kGoubet  ? PerModel::goubet_80211p(mode->rate_mbps * 1e6, c.bandwidth_mhz * 1e6)
                                                             : PerModel::logistic(RadioTech::kIeee80211p, c.mcs));
    CsmaParams cp;
    cp.mcs = c.mcs;
    cp.receiver_lock = c.csma_receiver_lock;
    cp.per_over_segments = c.csma_per_over_segments;
    cp.tx_power_dbm = c.tx_power_dbm;
    cp.bandwidth_hz = c.bandwidth_mhz * 1e6;
    csma = std::make_unique<CsmaMac>(medium, q, cp, per, sink);
    RngStream ph(c.seed, "study.phase");
    std::int64_t id = 0;
    for (int v = 0; v < n; ++v) {
      const double phase = ph.uniform(0.0, period_s);
      for (double t = phase; t < c.duration_s; t += period_s) csma->enqueue(v, Time::from_seconds(t), c.packet_bytes, id++);
    }
    q.schedule(warm, kPriorityMac + 1, [&] {
      for (int v = 0; v < n; ++v) busy_at_warm.push_back(csma->busy_time(v));
    });
  } else {
    LteSidelinkConfig phy;
    phy.bandwidth_mhz = c.bandwidth_mhz;
    phy.subchannel_size_prb = c.subchannel_size_prb;
    phy.mcs = c.mcs;
    auto rate = lte_rate_bps(phy, phy.n_subchannels());
    if (!rate) return Error{"--set mcs/bandwidth: " + rate.error().message};
    if (c.per_model == PerChoice::kGoubet) return Error{"--set per_model=goubet: an 802.11p FER table, for mac=csma only"};
    AC_ASSIGN_OR_RETURN(const PerModel per,
                        c.per_model == PerChoice::kThreshold
                            ? PerModel::threshold_lte(c.packet_bytes, phy.n_subchannels() * phy.subchannel_size_prb - phy.pscch_prb)
                            : PerModel::logistic(RadioTech::kLteV2x, c.mcs));
    TdmaParams tp;
    tp.tx_power_dbm = c.tx_power_dbm;
    tp.bandwidth_hz = c.bandwidth_mhz * 1e6;
    tp.rate_bps = *rate;
    tdma = std::make_unique<TdmaMac>(medium, q, tp, per, sink);
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) all[v] = v;
    const Time interval = Time::from_seconds(period_s);
    std::int64_t id = 0;
    double busy_share = 0.0;
    for (Time t{}; t + interval <= until; t += interval) {
      TdmaSchedule s = round_robin_schedule(all, c.packet_bytes, *rate, id);
      s.interval = interval;
      id += n;
      Time used{};
      for (const auto& sl : s.slots) used += sl.duration;
      busy_share = static_cast<double>(used.ns) / static_cast<double>(interval.ns);
      if (auto st = tdma->execute(s, t); !st)
        return Error{"TDMA round robin of " + std::to_string(n) + " vehicles does not fit: " + st.error().message};
    }
    cbr_samples.push_back(busy_share);
  }

  q.run_until(until);

  if (csma) {
    const double span_ns = static_cast<double>((until - warm).ns);
    for (int v = 0; v < n; ++v) cbr_samples.push_back(static_cast<double>((csma->busy_time(v) - busy_at_warm[v]).ns) / span_ns);
  }
  res.packets = packets;
  res.prr = prr.bins();
  res.latency = summarize_latency(std::move(latency));
  if (!cbr_samples.empty()) {
    double s = 0.0;
    for (double x : cbr_samples) s += x;
    res.channel_busy_ratio = s / static_cast<double>(cbr_samples.size());
  }
  return res;
}

}  // namespace autocast::radio
