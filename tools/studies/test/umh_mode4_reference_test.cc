// The mode-4 reference data (tools/studies/umh_mode4_reference.h): every published configuration reads
// with its 21 distances, its settings are valid highway-study settings, and a bad file is an error.
#include <gtest/gtest.h>

#include "tools/studies/highway_study.h"
#include "tools/studies/umh_mode4_reference.h"

namespace autocast::radio {
namespace {

TEST(Umh2019, EveryConfigurationReadsAndItsSettingsApply) {
  const auto file = umh2019_data_file(AUTOCAST_SOURCE_DIR);
  ASSERT_EQ(umh2019_configs().size(), 12u);
  for (const auto& c : umh2019_configs()) {
    auto pdr = umh2019_published(file, c);
    ASSERT_TRUE(pdr.ok()) << pdr.error().message;
    EXPECT_EQ(pdr->size(), 21u);
    EXPECT_GT(pdr->at(0), 0.97);                  // near the sender: only half-duplex losses
    EXPECT_LT(pdr->at(500), pdr->at(25));         // falls with distance
    HighwayStudyConfig hc;
    for (const auto& s : umh2019_settings(c, 1)) EXPECT_TRUE(apply_setting(hc, s).ok()) << s;
    EXPECT_EQ(hc.mac, MacKind::kSps);
    EXPECT_EQ(hc.subchannel_size_prb * c.subchannels <= 50, true);
  }
}

TEST(Umh2019, MissingFileOrConfigurationIsAnError) {
  EXPECT_FALSE(umh2019_published("/nonexistent.csv", {0.1, 10, 20, 4}).ok());
  EXPECT_FALSE(umh2019_published(umh2019_data_file(AUTOCAST_SOURCE_DIR), {0.5, 10, 20, 4}).ok());
}

}  // namespace
}  // namespace autocast::radio
