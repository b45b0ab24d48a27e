// The data-plane MAC registry (radio_models/data_plane_mac.h): the three MACs under their names, each
// factory makes its MAC, busy thresholds as their standards give them, unknown names listed.
#include "radio_models/data_plane_mac.h"

#include <gtest/gtest.h>

namespace autocast::radio {
namespace {

TEST(MacRegistry, TheThreeMacsWithTheirBusyThresholds) {
  EXPECT_EQ(mac_names(), (std::vector<std::string>{"tdma", "csma", "sps"}));
  const std::pair<const char*, double> expected[] = {{"tdma", -94.0}, {"csma", -85.0}, {"sps", -94.0}};
  for (const auto& [name, cbr] : expected) {
    auto e = find_mac(name);
    ASSERT_TRUE(e.ok()) << name;
    EXPECT_EQ((*e)->cbr_threshold_dbm, cbr) << name;
    EXPECT_FALSE((*e)->doc.empty());
    MacSettings s;
    s.nodes = 3;
    EXPECT_NE((*e)->make(s), nullptr) << name;
  }
}

TEST(MacRegistry, UnknownNameListsTheRegisteredOnes) {
  auto e = find_mac("aloha");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message, "MAC 'aloha': expected one of tdma, csma, sps");
}

}  // namespace
}  // namespace autocast::radio
