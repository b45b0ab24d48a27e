#include "sim/core/digest.h"

#include <fstream>

#include <gtest/gtest.h>

namespace autocast {
namespace {

std::filesystem::path write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(Digest, IsContentNotNameOrFolder) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "digest_test";
  const auto a = digest_file("route", write(dir / "a" / "x.rou.xml", "<routes/>"));
  const auto b = digest_file("route", write(dir / "b" / "x.rou.xml", "<routes/>"));
  const auto c = digest_file("route", write(dir / "c" / "x.rou.xml", "<routes> </routes>"));
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->digest, b->digest);
  EXPECT_NE(a->digest, c->digest);
  EXPECT_NE(a->path, b->path);
  EXPECT_EQ(a->digest.size(), 32u);
  EXPECT_EQ(a->path, std::filesystem::absolute(dir / "a" / "x.rou.xml").lexically_normal().string());
}

TEST(Digest, MissingFileNamesIt) {
  const auto d = digest_file("net", "/no/such/dir/n.net.xml");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("/no/such/dir/n.net.xml: cannot read the net file"), std::string::npos) << d.error().message;
}

TEST(Digest, SaltsSeparateTheTwoHalves) {
  // Stable values: a run id computed by another build of the same source must agree.
  EXPECT_EQ(digest_hex(""), digest_hex(""));
  EXPECT_NE(digest_hex("a"), digest_hex("b"));
  EXPECT_NE(digest_hex("a", "x"), digest_hex("a", "y"));
  EXPECT_EQ(digest_hex("").substr(0, 16), "cbf29ce484222325");  // FNV-1a 64 offset basis (empty input)
}

}  // namespace
}  // namespace autocast
