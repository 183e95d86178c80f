#pragma once
// The bodies of the API's requests, read from their JSON into what the services take. Every reader
// refuses, with where and what, a body that is not what its endpoint documents (docs/api/openapi.json);
// none throws, and none recurses on the input: a body nesting deeper than kMaxJsonDepth levels or
// holding a list or object of more than kMaxJsonEntries entries is refused before it is parsed.
// (These are the parsers of outside input that fuzz/ drives.)

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scanstation/common/error.hpp"
#include "scanstation/server/garment_service.hpp"

namespace scanstation::server {

inline constexpr std::size_t kMaxJsonDepth = 64;
// The most entries of any one list or object: a sketch of 100,000 points fits in one stroke.
inline constexpr std::size_t kMaxJsonEntries = 200'000;

// The body as JSON; InvalidInput naming the limit or the parse error's place.
Result<nlohmann::json> parseRequestJson(std::string_view text);

// POST /api/v1/scans: {"consent": true, "consent_version": TEXT, "field_recording": BOOL}.
struct ScanStartBody {
  bool consent = false;         // the customer agreed to be scanned and to the data being kept
  std::string consentVersion;   // of the consent text they read: required with consent
  bool fieldRecording = false;  // the separate consent to keep the frames as a field recording
};
Result<ScanStartBody> scanStartFromJson(std::string_view text);

// POST /api/v1/operator/test-scan: empty, or {"keep_frames": BOOL}.
struct TestScanBody {
  bool keepFrames = false;
};
Result<TestScanBody> testScanFromJson(std::string_view text);

// Which garments a request's body may describe: a new one of either kind (where "strokes" without
// a pattern is a sketch's strokes document), or a change of an existing one (where it is length strokes).
enum class GarmentBody { New, Change };
Result<GarmentRequest> garmentRequestFromJson(std::string_view text, GarmentBody kind);

}  // namespace scanstation::server
