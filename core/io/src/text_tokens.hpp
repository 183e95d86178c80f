#pragma once
// Tokens and numbers of the text formats core/io reads (OBJ, PLY headers and ascii bodies):
// one implementation, private to this module.

#include <array>
#include <charconv>
#include <expected>
#include <string>
#include <string_view>
#include <system_error>

namespace scanstation::text {

inline bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Removes and returns the next blank-separated token of `rest`; empty when none is left.
inline std::string_view nextToken(std::string_view& rest) {
  std::size_t begin = 0;
  while (begin < rest.size() && isBlank(rest[begin])) ++begin;
  std::size_t end = begin;
  while (end < rest.size() && !isBlank(rest[end])) ++end;
  const std::string_view token = rest.substr(begin, end - begin);
  rest.remove_prefix(end);
  return token;
}

// Text as it may be quoted in a message: bytes that are not printable ASCII as \xNN, and cut
// short, so that binary junk or an endless line gives a readable message.
inline std::string quoteForMessage(std::string_view text) {
  constexpr std::size_t kMaxShown = 32;
  constexpr std::string_view kHex = "0123456789abcdef";
  std::string out = "'";
  for (const char c : text.substr(0, kMaxShown)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    }
  }
  out += text.size() > kMaxShown ? "'..." : "'";
  return out;
}

// A whole token as a number (an optional leading '+' allowed); std::errc says why not.
template <typename T>
std::expected<T, std::errc> parseNumber(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  T value{};
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc{}) return std::unexpected(ec);
  if (ptr != end) return std::unexpected(std::errc::invalid_argument);
  return value;
}

// Appends a number in its shortest form that reads back exactly.
template <typename T>
void appendNumber(std::string& out, T value) {
  std::array<char, 32> buffer;  // enough for any float in shortest form and any 64-bit integer
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), end);
}

}  // namespace scanstation::text
