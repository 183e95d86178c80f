#include "scanstation/server/access.hpp"

#include <sys/random.h>

#include <span>
#include <vector>

#include "scanstation/io/sha256.hpp"

namespace scanstation::server {

std::string randomHex(std::size_t bytes) {
  std::vector<unsigned char> random(bytes);
  std::size_t filled = 0;
  while (filled < bytes) {
    const ssize_t n = ::getrandom(random.data() + filled, bytes - filled, 0);
    // getrandom only fails before the kernel's pool is seeded at boot, or on EINTR: retry.
    if (n > 0) filled += std::size_t(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned char b : random) {
    hex += kHex[b >> 4];
    hex += kHex[b & 15];
  }
  return hex;
}

std::string tokenDigest(std::string_view token) {
  return sha256Hex(std::as_bytes(std::span(token.data(), token.size())));
}

bool constantTimeEquals(std::string_view a, std::string_view b) {
  // Digests first: equal lengths, so the loop's length says nothing about the secret.
  const std::string x = tokenDigest(a), y = tokenDigest(b);
  unsigned char difference = 0;
  for (std::size_t i = 0; i < x.size(); ++i) difference |= static_cast<unsigned char>(x[i] ^ y[i]);
  return difference == 0;
}

std::string_view bearerToken(std::string_view authorization) {
  constexpr std::string_view kScheme = "Bearer ";
  if (!authorization.starts_with(kScheme)) return {};
  return authorization.substr(kScheme.size());
}

void FailedAttempts::forgetOld(std::int64_t nowMs) {
  const std::int64_t windowMs = std::chrono::milliseconds(kWindow).count();
  while (!failures_.empty() && failures_.front() + windowMs <= nowMs) failures_.pop_front();
}

bool FailedAttempts::record() {
  const std::int64_t now = now_();
  std::lock_guard lock(mutex_);
  forgetOld(now);
  failures_.push_back(now);
  // Bounded: while locked no token is even looked at, so no failure is recorded.
  return failures_.size() == kLimit;
}

std::chrono::seconds FailedAttempts::lockedFor() {
  const std::int64_t now = now_();
  std::lock_guard lock(mutex_);
  forgetOld(now);
  if (failures_.size() < kLimit) return std::chrono::seconds(0);
  const std::int64_t leftMs = failures_.front() + std::chrono::milliseconds(kWindow).count() - now;
  return std::chrono::seconds((leftMs + 999) / 1000);
}

}  // namespace scanstation::server
