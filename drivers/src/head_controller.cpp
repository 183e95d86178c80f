#include "scanstation/drivers/head_controller.hpp"

#include <utility>

namespace scanstation {

std::vector<std::string> faultNames(std::uint16_t faults) {
  // docs/head-controller-protocol.md, "Fault bits".
  static constexpr std::pair<int, const char*> kNames[] = {
      {0, "over temperature"},     {1, "projector light failed"}, {2, "fan stalled"},
      {4, "supply under voltage"}, {5, "own interlock input open"}, {15, "controller internal error"},
  };
  std::vector<std::string> names;
  std::uint16_t known = 0;
  for (const auto& [bit, name] : kNames) {
    known |= static_cast<std::uint16_t>(1u << bit);
    if (faults & (1u << bit)) names.emplace_back(name);
  }
  for (int bit = 0; bit < 16; ++bit)
    if ((faults & ~known) & (1u << bit)) names.push_back("unknown fault bit " + std::to_string(bit));
  return names;
}

std::string faultText(std::uint16_t faults) {
  std::string text;
  for (const auto& name : faultNames(faults)) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::string describe(const ControllerIdentity& identity) {
  return "firmware " + std::to_string(identity.firmwareMajor) + "." + std::to_string(identity.firmwareMinor) + ", " +
         std::to_string(identity.projectorWidth) + "x" + std::to_string(identity.projectorHeight) + ", " +
         std::to_string(identity.patternCount) + " patterns";
}

}  // namespace scanstation
