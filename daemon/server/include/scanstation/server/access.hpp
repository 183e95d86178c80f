#pragma once
// Credentials: random tokens, their digests (only digests are stored), and a comparison that
// takes the same time wherever the first difference is.

#include <cstddef>
#include <string>
#include <string_view>

namespace scanstation::server {

// `bytes` random bytes from the kernel's generator, as lower-case hex.
std::string randomHex(std::size_t bytes);
// SHA-256 of the token, lower-case hex: what the store keeps of a customer's token.
std::string tokenDigest(std::string_view token);
bool constantTimeEquals(std::string_view a, std::string_view b);

// The token of an "Authorization: Bearer TOKEN" header; empty when the header is not one.
std::string_view bearerToken(std::string_view authorization);

}  // namespace scanstation::server
