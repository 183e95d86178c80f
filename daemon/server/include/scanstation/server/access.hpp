#pragma once
// Credentials: random tokens, their digests (only digests are stored), a comparison that takes
// the same time wherever the first difference is, and the brake on guessing them.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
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

// Wrong tokens of the last minute, all callers together: past kLimit, every token is refused until
// the oldest of them is a minute old, so that guessing one takes lifetimes, not hours.
// Threads: any.
class FailedAttempts {
 public:
  using Clock = std::function<std::int64_t()>;  // Unix milliseconds now
  static constexpr std::size_t kLimit = 10;
  static constexpr std::chrono::seconds kWindow{60};

  explicit FailedAttempts(Clock now) : now_(std::move(now)) {}
  // One more wrong token; true when it is the one that locks.
  bool record();
  // How long every token is still refused; zero when it is not.
  std::chrono::seconds lockedFor();

 private:
  void forgetOld(std::int64_t nowMs);

  Clock now_;
  std::mutex mutex_;
  std::deque<std::int64_t> failures_;  // when, oldest first
};

}  // namespace scanstation::server
