#include "radio_models/sps_bulk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "radio_models/link_budget.h"
#include "sim/core/check.h"
#include "sim/core/event_queue.h"

namespace autocast::radio {

SpsBulkMac::SpsBulkMac(int n_nodes, SpsBulkParams p, std::uint64_t seed) : p_(p), seed_(seed) {
  AC_CHECK(p_.rate_bps > 0.0 && p_.subframes_per_rri > 0);
  resize(n_nodes);
}

SpsBulkMac::Node SpsBulkMac::fresh_node(int i) const {
  Node n;
  n.rssi_mw.assign(static_cast<std::size_t>(p_.subframes_per_rri), 0.0);
  n.sci_rsrp_dbm.assign(static_cast<std::size_t>(p_.subframes_per_rri), -std::numeric_limits<double>::infinity());
  n.own.assign(static_cast<std::size_t>(p_.subframes_per_rri), 0);
  // One stream per node slot and occupant: a reused slot must not replay the old vehicle's draws.
  n.rng = RngStream(seed_, "radio.sps_bulk", (static_cast<std::uint64_t>(i) << 32) + static_cast<std::uint64_t>(reselections_));
  return n;
}

void SpsBulkMac::resize(int n_nodes) {
  AC_CHECK_GE(n_nodes, this->n_nodes());
  for (int i = this->n_nodes(); i < n_nodes; ++i) nodes_.push_back(fresh_node(i));
}

void SpsBulkMac::reset_node(int i) { nodes_[static_cast<std::size_t>(i)] = fresh_node(i); }

int SpsBulkMac::bytes_per_tb() const { return std::max(1, static_cast<int>(p_.rate_bps * 1e-3 / 8.0)); }

// TS 36.213 §14.1.1.6 once per resource needed: each pick leaves the candidate set (marked
// unmonitored so it cannot be picked again); when nothing is left to pick, a uniform free one.
void SpsBulkMac::select(int v, int k) {
  Node& n = nodes_[static_cast<std::size_t>(v)];
  std::vector<SpsCandidate> c(static_cast<std::size_t>(p_.subframes_per_rri));
  for (int s = 0; s < p_.subframes_per_rri; ++s) {
    const auto i = static_cast<std::size_t>(s);
    c[i].subframe = s;
    c[i].unmonitored = n.own[i] != 0;
    c[i].reserved_rsrp_dbm = n.sci_rsrp_dbm[i];
    c[i].avg_rssi_mw = n.rssi_mw[i];
  }
  std::vector<std::uint8_t> taken(c.size(), 0);
  n.reserved.clear();
  for (int r = 0; r < k; ++r) {
    const SpsSelection sel = sps_select(c, p_.rsrp_threshold_dbm, p_.min_candidate_ratio, p_.threshold_step_db, n.rng);
    int pick = sel.chosen;
    if (pick < 0) {
      std::vector<int> free;
      for (std::size_t i = 0; i < c.size(); ++i)
        if (!taken[i]) free.push_back(static_cast<int>(i));
      if (free.empty()) break;
      pick = free[static_cast<std::size_t>(n.rng.uniform_int(0, static_cast<std::int64_t>(free.size()) - 1))];
    }
    taken[static_cast<std::size_t>(pick)] = 1;
    c[static_cast<std::size_t>(pick)].unmonitored = true;
    n.reserved.push_back(static_cast<int>(c[static_cast<std::size_t>(pick)].subframe));
  }
  std::sort(n.reserved.begin(), n.reserved.end());
  n.rc = static_cast<int>(n.rng.uniform_int(p_.rc_min, p_.rc_max));
  ++reselections_;
}

void SpsBulkMac::run_interval(Medium& medium, std::span<const SpsBulkPacket> packets, const PerModel& per,
                              const RxSink& sink) {
  AC_CHECK_EQ(medium.n_nodes(), n_nodes());
  const int cap = bytes_per_tb();
  // Per sender: its packets in order, and the TBs they fill back to back.
  std::map<int, std::vector<std::size_t>> by_sender;
  for (std::size_t k = 0; k < packets.size(); ++k) by_sender[packets[k].sender].push_back(k);
  struct Piece { std::size_t packet; bool last; };
  struct Tb { int sender; int subframe; std::vector<Piece> pieces; };
  std::vector<Tb> tbs;
  for (auto& [v, list] : by_sender) {
    AC_CHECK(v >= 0 && v < n_nodes());
    std::int64_t bytes = 0;
    for (std::size_t k : list) bytes += packets[k].bytes;
    const int need = static_cast<int>(std::min<std::int64_t>((bytes + cap - 1) / cap, p_.subframes_per_rri));
    Node& n = nodes_[static_cast<std::size_t>(v)];
    if (static_cast<int>(n.reserved.size()) < need || (n.rc <= 0 && !n.rng.bernoulli(p_.keep_probability))) select(v, need);
    else if (n.rc <= 0) n.rc = static_cast<int>(n.rng.uniform_int(p_.rc_min, p_.rc_max));
    const int used = std::min<int>(need, static_cast<int>(n.reserved.size()));
    // Fill TB by TB; a packet whose last byte falls beyond the last used TB is not sent.
    std::int64_t offset = 0;
    const std::size_t first_tb = tbs.size();
    for (int t = 0; t < used; ++t) tbs.push_back({v, n.reserved[static_cast<std::size_t>(t)], {}});
    for (std::size_t k : list) {
      const std::int64_t from = offset, to = offset + std::max(packets[k].bytes, 1);
      offset = to;
      const std::int64_t last_tb = (to - 1) / cap;
      if (last_tb >= used) break;
      for (std::int64_t t = from / cap; t <= last_tb; ++t) tbs[first_tb + static_cast<std::size_t>(t)].pieces.push_back({k, t == last_tb});
    }
    if (used > 0) --n.rc;
  }

  // Every TB on air in its subframe; the medium decides each receiver by SINR.
  EventQueue q;
  std::vector<std::pair<std::size_t, RxOutcome>> tb_outcomes;  // (tb, outcome)
  for (std::size_t t = 0; t < tbs.size(); ++t) {
    TxRequest r;
    r.sender = tbs[t].sender;
    r.start = Time::from_ms(tbs[t].subframe);
    r.duration = Time::from_ms(1);
    r.n_subchannels = 1;
    r.tx_power_dbm = p_.tx_power_dbm;
    r.bandwidth_hz = p_.bandwidth_hz;
    r.bytes = cap;
    r.packet_id = static_cast<std::int64_t>(t);
    r.per = &per;
    schedule_transmission(q, medium, r, [&tb_outcomes, t](const TxRecord&, std::vector<RxOutcome>& out) {
      for (const auto& o : out) tb_outcomes.emplace_back(t, o);
    });
  }
  while (q.run_next()) {}

  // What every node sensed, for the next RRI's selections.
  for (auto& n : nodes_) {
    std::fill(n.rssi_mw.begin(), n.rssi_mw.end(), 0.0);
    std::fill(n.sci_rsrp_dbm.begin(), n.sci_rsrp_dbm.end(), -std::numeric_limits<double>::infinity());
    std::fill(n.own.begin(), n.own.end(), 0);
  }
  for (const Tb& tb : tbs) nodes_[static_cast<std::size_t>(tb.sender)].own[static_cast<std::size_t>(tb.subframe)] = 1;
  const double re_db = 10.0 * std::log10(12.0 * p_.n_prb);  // PSSCH-RSRP per resource element
  for (const auto& [t, o] : tb_outcomes) {
    if (o.half_duplex) continue;
    Node& y = nodes_[static_cast<std::size_t>(o.receiver)];
    const auto s = static_cast<std::size_t>(tbs[t].subframe);
    y.rssi_mw[s] += dbm_to_mw(o.rx_power_dbm);
    // The SCI announces the same subframe next RRI while the sender's counter runs.
    if (o.sinr_db >= p_.sci_min_sinr_db && nodes_[static_cast<std::size_t>(o.sender)].rc > 0)
      y.sci_rsrp_dbm[s] = std::max(y.sci_rsrp_dbm[s], o.rx_power_dbm - re_db);
  }

  // Packet outcomes: all TBs received; SINR of the worst one, end of the last one.
  std::map<std::pair<std::size_t, int>, RxOutcome> result;  // (packet, receiver)
  for (const auto& [t, o] : tb_outcomes) {
    for (const Piece& piece : tbs[t].pieces) {
      auto [it, inserted] = result.try_emplace({piece.packet, o.receiver}, o);
      RxOutcome& r = it->second;
      if (inserted) {
        r.packet_id = packets[piece.packet].packet_id;
        r.generated = Time{};
      } else {
        r.delivered = r.delivered && o.delivered;
        r.half_duplex = r.half_duplex || o.half_duplex;
        r.sinr_db = std::min(r.sinr_db, o.sinr_db);
        r.rx_power_dbm = std::min(r.rx_power_dbm, o.rx_power_dbm);
      }
      if (piece.last) r.end = o.end;
    }
  }
  if (sink)
    for (const auto& [key, o] : result) sink(o);
}

}  // namespace autocast::radio
