#include "results/v2x_stats.h"

namespace autocast::results {

void V2xStats::fill(RunResult& r, bool sharing) const {
  if (sharing) {
    if (requested_reward > 0) r.reward_ratio = delivered_reward / requested_reward;
    if (scheduled_reward > 0) r.delivered_scheduled_ratio = delivered_reward / scheduled_reward;
    if (intended > 0) r.object_loss_rate = 1.0 - static_cast<double>(delivered) / static_cast<double>(intended);
    if (delivered > 0) r.scheduled_latency_ms = latency_ms_sum / static_cast<double>(delivered);
  }
  if (fused > 0) r.staleness_ms = staleness_ms_sum / static_cast<double>(fused);
  r.defense = defense;
}

}  // namespace autocast::results
