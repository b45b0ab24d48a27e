#include "radio_models/sps_mac.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "radio_models/link_budget.h"
#include "sim/core/check.h"

namespace autocast::radio {

SpsSelection sps_select(std::span<const SpsCandidate> c, double threshold_dbm, double min_ratio, double step_db,
                        RngStream& rng) {
  SpsSelection s;
  const std::size_t total = c.size();
  const auto need = static_cast<std::size_t>(std::ceil(min_ratio * static_cast<double>(total) - 1e-9));
  s.threshold_dbm = threshold_dbm;
  // Steps 4-7: exclude unmonitored and reserved-above-threshold candidates; while fewer than
  // min_ratio * M_total remain, raise the threshold by 3 dB and start again from the full set.
  for (;;) {
    s.set_a.clear();
    for (std::size_t i = 0; i < total; ++i) {
      if (c[i].unmonitored) continue;
      if (c[i].reserved_rsrp_dbm > s.threshold_dbm) continue;
      s.set_a.push_back(static_cast<int>(i));
    }
    if (s.set_a.size() >= need || s.raises >= 200) break;
    s.threshold_dbm += step_db;
    ++s.raises;
  }
  // Step 8: S_B = the candidates of S_A with the smallest average S-RSSI until |S_B| >= 0.2 M_total.
  s.set_b = s.set_a;
  std::stable_sort(s.set_b.begin(), s.set_b.end(),
                   [&](int a, int b) { return c[a].avg_rssi_mw < c[b].avg_rssi_mw; });
  if (s.set_b.size() > need) s.set_b.resize(std::max<std::size_t>(need, 1));
  if (!s.set_b.empty()) s.chosen = s.set_b[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(s.set_b.size()) - 1))];
  return s;
}

int draw_reselection_counter(const SpsParams& p, RngStream& rng) {
  return static_cast<int>(rng.uniform_int(p.rc_min, p.rc_max));
}

Expected<SpsParams> SpsMac::checked(SpsParams p) {
  AC_TRY(lte_subchannels_needed(p.packet_bytes, p.phy));
  if (p.rri_ms <= 0) return Error{"rri_ms = " + std::to_string(p.rri_ms) + " must be > 0"};
  if (p.t1_ms < 0 || p.t2_ms > p.rri_ms || p.t1_ms > p.t2_ms)
    return Error{"selection window [T1, T2] = [" + std::to_string(p.t1_ms) + ", " + std::to_string(p.t2_ms) +
                 "] ms must satisfy 0 <= T1 <= T2 <= RRI"};
  if (p.sensing_window_ms < p.rri_ms || p.sensing_window_ms % p.rri_ms != 0)
    return Error{"sensing window " + std::to_string(p.sensing_window_ms) + " ms must be a multiple of the RRI"};
  if (p.rc_min < 1 || p.rc_max < p.rc_min)
    return Error{"reselection counter range [" + std::to_string(p.rc_min) + ", " + std::to_string(p.rc_max) + "] is invalid"};
  if (!(p.keep_probability >= 0.0 && p.keep_probability <= 1.0))
    return Error{"keep_probability = " + std::to_string(p.keep_probability) + " must be in [0, 1]"};
  if (!(p.min_candidate_ratio > 0.0 && p.min_candidate_ratio <= 1.0))
    return Error{"min_candidate_ratio must be in (0, 1]"};
  return p;
}

SpsMac::SpsMac(Medium& medium, EventQueue& q, SpsParams p, PerModel per, std::vector<int> phase_ms, RxSink sink)
    : medium_(medium), q_(q), p_(p), per_(per), sink_(std::move(sink)) {
  l_ = lte_subchannels_needed(p.packet_bytes, p.phy).value();
  groups_ = p.phy.n_subchannels() / l_;
  data_prb_ = l_ * p.phy.subchannel_size_prb;
  data_bw_hz_ = data_prb_ * 180e3;
  AC_CHECK_EQ(static_cast<int>(phase_ms.size()), medium.n_nodes());
  veh_.resize(phase_ms.size());
  for (std::size_t v = 0; v < veh_.size(); ++v) {
    Vehicle& x = veh_[v];
    x.phase_ms = phase_ms[v];
    x.rssi_mw.assign(static_cast<std::size_t>(p.sensing_window_ms * groups_), 0.0);
    x.rssi_sf.assign(static_cast<std::size_t>(p.sensing_window_ms), -1);
    x.own_sf.assign(static_cast<std::size_t>(p.sensing_window_ms), -1);
    x.sci_rsrp_dbm.assign(static_cast<std::size_t>(p.rri_ms * groups_), 0.0);
    x.sci_sf.assign(static_cast<std::size_t>(p.rri_ms * groups_), -1);
    rng_.emplace_back(medium.config().seed, "radio.sps", v);
  }
}

void SpsMac::start(Time until) {
  for (int v = 0; v < static_cast<int>(veh_.size()); ++v) {
    const std::int64_t sf = veh_[v].phase_ms;
    q_.schedule(Time::from_ms(sf), kPriorityMac, [this, v, sf, until] { generate(v, sf, until); });
  }
}

std::vector<SpsCandidate> SpsMac::candidates(int v, std::int64_t g) const {
  const Vehicle& x = veh_[v];
  const int rri = p_.rri_ms, w = p_.sensing_window_ms;
  const auto own = [&](std::int64_t z) { return (z >= 0 && x.own_sf[ring(z)] == z) || z == x.next_tx_sf; };
  std::vector<SpsCandidate> out;
  out.reserve(static_cast<std::size_t>((p_.t2_ms - p_.t1_ms + 1) * groups_));
  for (std::int64_t s = g + p_.t1_ms; s <= g + p_.t2_ms; ++s) {
    // Subframes z = s - k*RRI inside the sensing window (g - W, g].
    bool unmonitored = false;
    for (std::int64_t z = s - rri; z > g - w; z -= rri) {
      if (z <= g && own(z)) unmonitored = true;
    }
    for (int grp = 0; grp < groups_; ++grp) {
      SpsCandidate c;
      c.subframe = s;
      c.group = grp;
      c.unmonitored = unmonitored;
      // An SCI decoded in subframe s - RRI announces the same resource in s (TS 36.213 §14.1.1.6 step 6).
      const std::int64_t z1 = s - rri;
      if (z1 >= 0) {
        const auto k = static_cast<std::size_t>((z1 % rri) * groups_ + grp);
        if (x.sci_sf[k] == z1) c.reserved_rsrp_dbm = x.sci_rsrp_dbm[k];
      }
      // S-RSSI averaged over the monitored subframes s - k*RRI of the window (TS 36.213 step 8).
      double sum = 0.0;
      int n = 0;
      for (std::int64_t z = s - rri; z > g - w; z -= rri) {
        if (z >= g || z < 0 || own(z)) continue;
        const std::size_t r = ring(z);
        sum += x.rssi_sf[r] == z ? x.rssi_mw[r * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(grp)] : 0.0;
        ++n;
      }
      c.avg_rssi_mw = n > 0 ? sum / n : 0.0;
      out.push_back(c);
    }
  }
  return out;
}

void SpsMac::select(int v, std::int64_t sf) {
  Vehicle& x = veh_[v];
  const std::vector<SpsCandidate> c = candidates(v, sf);
  const SpsSelection s = sps_select(c, p_.rsrp_threshold_dbm, p_.min_candidate_ratio, p_.threshold_step_db, rng_[v]);
  const int pick = s.chosen >= 0 ? s.chosen : static_cast<int>(rng_[v].uniform_int(0, static_cast<std::int64_t>(c.size()) - 1));
  x.offset_ms = static_cast<int>(c[pick].subframe - sf);
  x.group = c[pick].group;
  ++x.reselections;
}

void SpsMac::generate(int v, std::int64_t sf, Time until) {
  Vehicle& x = veh_[v];
  if (x.group < 0) {
    select(v, sf);
    x.rc = draw_reselection_counter(p_, rng_[v]);
  } else if (x.rc <= 0) {
    // TS 36.321 §5.14.1.1: at counter expiry keep the resource with probability probResKeep.
    if (!rng_[v].bernoulli(p_.keep_probability)) select(v, sf);
    x.rc = draw_reselection_counter(p_, rng_[v]);
  }
  const std::int64_t tx_sf = sf + x.offset_ms;
  x.next_tx_sf = tx_sf;
  if (Time::from_ms(tx_sf + 1) <= until) {
    TxRequest r;
    r.sender = v;
    r.start = Time::from_ms(tx_sf);
    r.duration = Time::from_ms(1);  // one subframe (TTI)
    r.first_subchannel = x.group * l_;
    r.n_subchannels = l_;
    r.tx_power_dbm = p_.tx_power_dbm;
    r.bandwidth_hz = data_bw_hz_;
    r.bytes = p_.packet_bytes;
    r.packet_id = packet_seq_++;
    r.generated = Time::from_ms(sf);
    r.per = &per_;
    schedule_transmission(q_, medium_, r, [this](const TxRecord& t, std::vector<RxOutcome>& out) { on_tx_end(t, out); });
  }
  const std::int64_t next = sf + p_.rri_ms;
  if (Time::from_ms(next) < until) q_.schedule(Time::from_ms(next), kPriorityMac, [this, v, next, until] { generate(v, next, until); });
}

void SpsMac::on_tx_end(const TxRecord& t, std::vector<RxOutcome>& out) {
  const std::int64_t s = t.req.start.ns / Time::from_ms(1).ns;
  const int grp = t.req.first_subchannel / l_;
  Vehicle& x = veh_[t.req.sender];
  x.own_sf[ring(s)] = s;
  --x.rc;
  ++transmissions_;
  latency_ms_.push_back((t.end() - t.req.generated).seconds() * 1e3);
  // PSSCH-RSRP is per resource element (15 kHz): total power over 12 subcarriers per PRB.
  const double re_db = 10.0 * std::log10(12.0 * data_prb_);
  for (const RxOutcome& o : out) {
    if (!o.half_duplex) {
      Vehicle& y = veh_[o.receiver];
      const std::size_t r = ring(s);
      if (y.rssi_sf[r] != s) {
        y.rssi_sf[r] = s;
        std::fill_n(y.rssi_mw.begin() + static_cast<std::ptrdiff_t>(r * groups_), groups_, 0.0);
      }
      y.rssi_mw[r * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(grp)] += dbm_to_mw(o.rx_power_dbm);
      if (o.sinr_db >= p_.sci_min_sinr_db) {
        const auto k = static_cast<std::size_t>((s % p_.rri_ms) * groups_ + grp);
        const double rsrp = o.rx_power_dbm - re_db;
        if (y.sci_sf[k] != s || rsrp > y.sci_rsrp_dbm[k]) y.sci_rsrp_dbm[k] = rsrp;
        y.sci_sf[k] = s;
      }
    }
    if (sink_) sink_(o);
  }
}

double SpsMac::channel_busy_ratio(int v, std::int64_t now_sf) const {
  const Vehicle& x = veh_[v];
  const int nsub = p_.phy.n_subchannels();
  const double noise_mw = dbm_to_mw(medium_.noise_dbm(p_.phy.subchannel_size_prb * 180e3));
  const double thr_mw = dbm_to_mw(p_.cbr_threshold_dbm);
  std::int64_t busy = 0, total = 0;
  for (std::int64_t z = std::max<std::int64_t>(0, now_sf - 100); z < now_sf; ++z) {
    if (x.own_sf[ring(z)] == z) continue;
    total += nsub;
    if (x.rssi_sf[ring(z)] != z) continue;
    for (int g = 0; g < groups_; ++g) {
      const double per_sub = x.rssi_mw[ring(z) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)] / l_ + noise_mw;
      if (per_sub > thr_mw) busy += l_;
    }
  }
  return total > 0 ? static_cast<double>(busy) / static_cast<double>(total) : 0.0;
}

}  // namespace autocast::radio
