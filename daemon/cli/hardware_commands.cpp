#include <cstdio>

#include "commands.hpp"
#include "scanstation/drivers/hardware/system_devices.hpp"

namespace scanstation::cli {

int runDevices(const DevicesArguments& args) {
  auto wiring = loadStationWiring(args.wiring);
  if (!wiring) return reportError("devices", wiring.error().message);
  const DeviceReport report = listDevices(*wiring);
  std::printf("station wiring %s (rig %s, %zu heads)\n", args.wiring.c_str(), wiring->rig.name.c_str(), wiring->heads.size());
  std::printf("%-11s %-40s %-11s %s\n", "KIND", "DEVICE", "HEAD", "DETAIL");
  if (report.found.empty()) std::printf("(nothing found)\n");
  for (const auto& item : report.found)
    std::printf("%-11s %-40s %-11s %s\n", item.kind.c_str(), item.name.c_str(), item.headId.empty() ? "-" : item.headId.c_str(),
                item.detail.c_str());
  if (report.missing.empty()) {
    std::printf("every device the wiring names is present\n");
    return 0;
  }
  std::printf("missing (%zu):\n", report.missing.size());
  for (const auto& line : report.missing) std::printf("  %s\n", line.c_str());
  std::printf("(while scanstationd runs a scan it holds the devices: stop it first for a full list)\n");
  return 1;
}

int runSelftest(const SelftestArguments& args) {
  auto wiring = loadStationWiring(args.wiring);
  if (!wiring) return reportError("selftest", wiring.error().message);
  const auto clock = std::make_shared<SteadyClock>();
  auto rig = HardwareRig::create(*wiring, systemHardwareDevices(clock), clock);
  if (auto ok = rig->open(); !ok) return reportError("selftest", ok.error().message);
  // Not configured: a controller that does not fit the rig is one head's finding, not the end.
  auto results = rig->selfTest(Microseconds(std::int64_t(args.frameTimeoutMs) * 1000));
  if (!results) return reportError("selftest", results.error().message);
  std::printf("%-11s %-6s %-7s %-6s %-6s %-6s %s\n", "HEAD", "RESULT", "TEMP", "DARK", "LIT", "GAIN", "IDENTITY / PROBLEMS");
  int failed = 0;
  for (const HeadSelfTest& t : *results) {
    failed += t.passed ? 0 : 1;
    std::printf("%-11s %-6s %5.1f C %6.1f %6.1f %6.0f %s\n", t.headId.c_str(), t.passed ? "ok" : "FAILED", t.temperatureC,
                t.darkMean, t.litMean, t.litGain, t.identity.c_str());
    for (const auto& problem : t.problems) std::printf("%-11s   %s\n", "", problem.c_str());
  }
  std::printf("%zu of %zu heads passed\n", results->size() - std::size_t(failed), results->size());
  return failed == 0 ? 0 : 1;
}

}  // namespace scanstation::cli
