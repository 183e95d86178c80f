#pragma once
// The station's secrets -- the operator's token and the station key that wraps every scan's key --
// come from systemd credentials (LoadCredentialEncrypted= in config/scanstationd.service, which
// systemd decrypts into $CREDENTIALS_DIRECTORY at start), or, outside systemd, from a file that
// only the daemon's user can read (docs/security.md). Each refusal says what is wrong and how to
// fix it. A secret handed back is the caller's to keep out of logs and to wipe when done.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "scanstation/common/error.hpp"

namespace scanstation::server {

inline constexpr std::string_view kOperatorTokenCredential = "operator-token";
inline constexpr std::string_view kStationKeyCredential = "station-key";
// A credential is a short text; anything bigger is the wrong file.
inline constexpr std::size_t kMaxCredentialBytes = 4096;

// The credential `name`: $CREDENTIALS_DIRECTORY/<name> when systemd passed it; otherwise the
// fallback file, which must be a regular file (not a link), owned by the daemon's user or root,
// with no group or other permission (chmod 600), of at most kMaxCredentialBytes. One trailing
// newline is stripped (echo and base64 end with one); an empty secret is refused.
Result<std::string> loadCredential(std::string_view name, const std::optional<std::filesystem::path>& fallback);

// The operator's token opens every scan: at least 32 printable ASCII characters without spaces, at
// least 10 of them different, and not the example shipped in the docs and the default config.
Status checkOperatorToken(std::string_view token);

using StationKey = std::array<unsigned char, 32>;

// A station key written as 64 hex digits or as the 44 characters of base64 of its 32 bytes
// (`head -c 32 /dev/urandom | base64`).
Result<StationKey> parseStationKey(std::string_view text);

// loadCredential and then the checks above, naming the credential in every message; the text of
// the station key is wiped once parsed.
Result<std::string> loadOperatorToken(const std::optional<std::filesystem::path>& fallback);
Result<StationKey> loadStationKey(const std::optional<std::filesystem::path>& fallback);

}  // namespace scanstation::server
