#include <gtest/gtest.h>

#include <filesystem>

#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

TEST(Validate, ARigHasAtMost255Heads) {
  const RigDefinition shipped =
      loadRigToml(std::filesystem::path(SCANSTATION_SOURCE_DIR) / "config/rigs/tc2-12-test.toml").value();
  auto rigOf = [&](std::size_t heads) {
    RigDefinition rig = shipped;
    rig.heads.clear();
    rig.schedule.clear();
    for (std::size_t i = 0; i < heads; ++i) {
      Head head = shipped.heads[i % shipped.heads.size()];
      head.id = "h" + std::to_string(i);
      head.serial.clear();
      rig.heads.push_back(head);
      rig.schedule.push_back({head.id});
    }
    return rig;
  };
  EXPECT_TRUE(validate(rigOf(255)));
  const auto tooMany = validate(rigOf(256));
  ASSERT_FALSE(tooMany);
  EXPECT_NE(tooMany.error().message.find("at most 255"), std::string::npos) << tooMany.error().message;
}

}  // namespace
}  // namespace scanstation
