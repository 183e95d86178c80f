#include "scanstation/server/scan_record.hpp"

#include <array>
#include <cstdio>
#include <ctime>
#include <utility>

namespace scanstation::server {
namespace {

constexpr std::array<std::pair<ScanState, std::string_view>, 5> kStates = {{
    {ScanState::ConsentGiven, "consent_given"},
    {ScanState::Capturing, "capturing"},
    {ScanState::Processing, "processing"},
    {ScanState::Ready, "ready"},
    {ScanState::Failed, "failed"},
}};
constexpr std::array<std::pair<ScanKind, std::string_view>, 2> kKinds = {{
    {ScanKind::Customer, "customer"},
    {ScanKind::Test, "test"},
}};

template <typename Enum, std::size_t N>
std::string_view nameOf(const std::array<std::pair<Enum, std::string_view>, N>& names, Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "unknown";
}

template <typename Enum, std::size_t N>
std::optional<Enum> valueOf(const std::array<std::pair<Enum, std::string_view>, N>& names, std::string_view text) {
  for (const auto& [v, name] : names)
    if (name == text) return v;
  return std::nullopt;
}

}  // namespace

std::string_view toString(ScanState state) { return nameOf(kStates, state); }
std::optional<ScanState> scanStateFromString(std::string_view text) { return valueOf(kStates, text); }
std::string_view toString(ScanKind kind) { return nameOf(kKinds, kind); }
std::optional<ScanKind> scanKindFromString(std::string_view text) { return valueOf(kKinds, text); }

std::string rfc3339(std::int64_t unixMs) {
  const std::time_t seconds = std::time_t(unixMs / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  char millis[8];
  std::snprintf(millis, sizeof millis, ".%03dZ", int(unixMs % 1000));
  return std::string(text, n) + millis;
}

namespace {

nlohmann::json consentToJson(const Consent& consent) {
  auto orNull = [](bool recorded, auto value) { return recorded ? nlohmann::json(value) : nlohmann::json(nullptr); };
  return {{"version", orNull(!consent.version.empty(), consent.version)},
          {"retention_seconds", orNull(consent.retentionSeconds > 0, consent.retentionSeconds)},
          {"at", orNull(consent.atMs > 0, rfc3339(consent.atMs))},
          {"field_recording", consent.fieldRecording}};
}

}  // namespace

nlohmann::json scanToJson(const ScanRecord& scan) {
  nlohmann::json json = {{"id", scan.id},
                         {"kind", toString(scan.kind)},
                         {"state", toString(scan.state)},
                         {"stage", scan.stage},
                         {"progress", scan.progress},
                         {"created_at", rfc3339(scan.createdAtMs)},
                         {"updated_at", rfc3339(scan.updatedAtMs)},
                         {"consent", consentToJson(scan.consent)},
                         {"keep_frames", scan.keepFrames}};
  if (scan.state == ScanState::Failed) json["failure"] = scan.failure;
  return json;
}

}  // namespace scanstation::server
