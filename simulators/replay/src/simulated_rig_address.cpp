#include <charconv>
#include <cstdint>

#include "scanstation/simulators/simulated_rig.hpp"

namespace scanstation {
namespace {

constexpr std::int64_t kMaxInterlockMs = 24LL * 3600 * 1000;  // a day: far longer than any scan

Error bad(std::string_view address, const std::string& what) {
  return Error{ErrorCode::InvalidInput, "rig address '" + std::string(address) + "': " + what};
}

template <typename T>
bool parseNumber(std::string_view text, T& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

Result<SimulatedRigOptions::FrameFault> parseFrameFault(std::string_view address, std::string_view key,
                                                        std::string_view value) {
  const auto colon = value.rfind(':');
  SimulatedRigOptions::FrameFault fault;
  if (colon == std::string_view::npos || colon == 0 || !parseNumber(value.substr(colon + 1), fault.frame))
    return fail(bad(address, std::string(key) + "=" + std::string(value) + ": expected HEAD:FRAME, e.g. front-low:5"));
  fault.headId = std::string(value.substr(0, colon));
  return fault;
}

}  // namespace

Result<SimulatedRigOptions> parseSimulatedRigAddress(std::string_view address) {
  constexpr std::string_view kScheme = "sim:";
  if (!address.starts_with(kScheme)) return fail(bad(address, "must start with 'sim:'"));
  std::string_view rest = address.substr(kScheme.size());
  const auto question = rest.find('?');
  SimulatedRigOptions options;
  options.recording = std::string(rest.substr(0, question));
  if (options.recording.empty()) return fail(bad(address, "no recording folder after 'sim:'"));
  if (question == std::string_view::npos) return options;

  std::string_view query = rest.substr(question + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const auto equals = item.find('=');
    if (equals == std::string_view::npos) return fail(bad(address, "'" + std::string(item) + "' is not key=value"));
    const std::string_view key = item.substr(0, equals), value = item.substr(equals + 1);
    if (key == "pace") {
      if (value != "fast" && value != "real") return fail(bad(address, "pace must be 'fast' or 'real'"));
      options.realTimePacing = value == "real";
    } else if (key == "disconnect" || key == "timeout" || key == "corrupt") {
      auto fault = parseFrameFault(address, key, value);
      if (!fault) return fail(fault.error());
      auto& list = key == "disconnect" ? options.disconnects : key == "timeout" ? options.timeouts : options.corruptions;
      list.push_back(std::move(*fault));
    } else if (key == "interlock_ms") {
      // from_chars also reads "nan", "inf" and 1e300, which no Microseconds can hold.
      double ms = 0;
      if (!parseNumber(value, ms) || !(ms >= 0 && ms <= kMaxInterlockMs))
        return fail(bad(address, "interlock_ms must be a number of milliseconds in 0.." + std::to_string(kMaxInterlockMs)));
      options.interlockOpensAt = Microseconds(static_cast<std::int64_t>(ms * 1000));
    } else {
      return fail(bad(address, "unknown key '" + std::string(key) + "' (pace, disconnect, timeout, corrupt, interlock_ms)"));
    }
  }
  return options;
}

}  // namespace scanstation
