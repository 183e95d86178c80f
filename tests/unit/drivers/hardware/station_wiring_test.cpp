// The station wiring's loader: the shipped files load, and every mistake is named with its
// file, line and key.
#include <gtest/gtest.h>

#include <fstream>

#include "scanstation/drivers/hardware/station_wiring.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace {

const std::filesystem::path kStations = SCANSTATION_SOURCE_DIR "/config/stations";

TEST(StationWiring, TheShippedWiringsLoadWithEveryHeadInTheRigsOrder) {
  for (const char* name : {"tc2-12.toml", "tc2-12-test.toml"}) {
    auto wiring = loadStationWiring(kStations / name);
    ASSERT_TRUE(wiring) << wiring.error().message;
    ASSERT_EQ(wiring->heads.size(), wiring->rig.heads.size());
    for (std::size_t i = 0; i < wiring->heads.size(); ++i) EXPECT_EQ(wiring->heads[i].headId, wiring->rig.heads[i].id);
    EXPECT_EQ(wiring->lines.chip, "scanstation-io");
    EXPECT_EQ(wiring->triggerPulse, Microseconds(100));
    EXPECT_EQ(wiring->findHead("left-mid")->strobe, "STROBE_LEFT_MID");
  }
}

// The test rig's wiring with `from` replaced by `to`, parsed as if it lay beside the shipped one.
Result<StationWiring> edited(const std::string& from, const std::string& to) {
  auto text = readFile(kStations / "tc2-12-test.toml");
  EXPECT_TRUE(text);
  const auto at = text->find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text->replace(at, from.size(), to);
  return parseStationWiring(*text, kStations / "edited.toml");
}

struct BadWiring {
  const char* name;
  std::string from, to;
  std::string expected;
};

class StationWiringRefuses : public ::testing::TestWithParam<BadWiring> {};

TEST_P(StationWiringRefuses, NamingWhereAndWhat) {
  auto wiring = edited(GetParam().from, GetParam().to);
  ASSERT_FALSE(wiring);
  EXPECT_NE(wiring.error().message.find(GetParam().expected), std::string::npos) << wiring.error().message;
  EXPECT_EQ(wiring.error().message.rfind(kStations / "edited.toml", 0), 0u) << wiring.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Mistakes, StationWiringRefuses,
    ::testing::Values(
        BadWiring{"UnknownKey", "trigger_pulse_us = 100", "trigger_pulse = 100", "edited.toml:12: lines.trigger_pulse: unknown key"},
        BadWiring{"PulseOutOfRange", "trigger_pulse_us = 100", "trigger_pulse_us = 0", "lines.trigger_pulse_us: 0 is out of range"},
        BadWiring{"NotToml", "[lines]", "[lines", "edited.toml:8:"},
        BadWiring{"Version", "version = 1", "version = 2", "version 2 is unsupported"},
        BadWiring{"NoRig", "rig = \"../rigs/tc2-12-test.toml\"", "rig = \"../rigs/missing.toml\"", "missing.toml"},
        BadWiring{"UnknownHead", "id = \"front-low\"", "id = \"front-lower\"", "heads[0] (front-lower): rig tc2-12-test has no head 'front-lower'"},
        BadWiring{"HeadNotWired", "id = \"front-low\"", "id = \"front-mid\"", "head 'front-mid' is wired twice"},
        BadWiring{"CameraTwice", "camera = \"TC2-C02\"", "camera = \"TC2-C01\"", "heads[1] (front-mid).camera: 'TC2-C01' is wired to two heads"},
        BadWiring{"LineTwice", "strobe = \"STROBE_FRONT_LOW\"", "strobe = \"SCAN_TRIGGER\"", "line 'SCAN_TRIGGER' is already lines.trigger"},
        BadWiring{"EmptyCamera", "camera = \"TC2-C03\"", "camera = \"\"", "heads[2].camera: expected a non-empty string"},
        BadWiring{"IntensityAsText", "intensity_per_mille = 1000", "intensity_per_mille = \"full\"", "projectors.intensity_per_mille: expected a whole number"}),
    [](const auto& param) { return std::string(param.param.name); });

TEST(StationWiring, AHeadOfTheRigLeftOutIsNamed) {
  auto text = readFile(kStations / "tc2-12-test.toml");
  ASSERT_TRUE(text);
  const auto at = text->find("[[heads]]\nid = \"right-high\"");
  ASSERT_NE(at, std::string::npos);
  auto wiring = parseStationWiring(text->substr(0, at), kStations / "edited.toml");
  ASSERT_FALSE(wiring);
  EXPECT_NE(wiring.error().message.find("head 'right-high' of rig tc2-12-test is not wired"), std::string::npos)
      << wiring.error().message;
}

}  // namespace
}  // namespace scanstation
