#include "radio_models/pathloss_reference.h"

namespace autocast::radio {

const std::vector<PathLossReferenceCase>& pathloss_reference_cases() {
  static const std::vector<PathLossReferenceCase> cases = {
      {PathLossModel::kTr37885Highway, LinkState::kLos, 1.0, {67.8170, 81.7964, 87.8170, 97.3595, 101.7964, 107.8170}},
      {PathLossModel::kTr37885Highway, LinkState::kNlosv, 1.0, {76.8170, 90.7964, 96.8170, 106.3595, 110.7964, 120.8170}},
      {PathLossModel::kTr37885Highway, LinkState::kNlos, 1.0, {81.4191, 102.3882, 111.4191, 125.7327, 132.3882, 141.4191}},
      {PathLossModel::kTr37885Urban, LinkState::kLos, 1.0, {69.4995, 81.1723, 86.1995, 94.1674, 97.8723, 102.8995}},
      {PathLossModel::kTr37885Urban, LinkState::kNlosv, 1.0, {78.4995, 90.1723, 95.1995, 103.1674, 106.8723, 115.8995}},
      {PathLossModel::kTr37885Urban, LinkState::kNlos, 1.0, {81.4191, 102.3882, 111.4191, 125.7327, 132.3882, 141.4191}},
      {PathLossModel::kFreeSpace, LinkState::kLos, 1.0, {67.8648, 81.8442, 87.8648, 97.4072, 101.8442, 107.8648}},
      {PathLossModel::kFreeSpace, LinkState::kNlosv, 1.0, {76.8648, 90.8442, 96.8648, 106.4072, 110.8442, 120.8648}},
      {PathLossModel::kTr36885B1, LinkState::kLos, 1.0, {65.1170, 88.0157, 100.0569, 119.1418, 128.0157, 140.0569}},
      {PathLossModel::kTr36885B1, LinkState::kLos, 0.0, {65.1170, 80.9837, 87.8170, 102.6334, 111.5073, 123.5485}},
      {PathLossModel::kTr36885B1, LinkState::kNlosv, 1.0, {74.1170, 97.0157, 109.0569, 128.1418, 137.0157, 153.0569}},
      {PathLossModel::kTr36885B1, LinkState::kNlos, 1.0, {62.5335, 99.6407, 119.6607, 149.3098, 160.8418, 174.2893}},
  };
  return cases;
}

const std::vector<B1Figure>& b1_channel_md_figures() {
  static const std::vector<B1Figure> figures = {{0.0, 300.0, 102.6}, {1.0, 300.0, 119.1}};
  return figures;
}

}  // namespace autocast::radio
