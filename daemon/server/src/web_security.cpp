#include "scanstation/server/web_security.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <span>

#include "scanstation/io/sha256.hpp"
#include "scanstation/server/config.hpp"

namespace scanstation::server {
namespace {

// "host:port", "[v6]:port" or "host": the host and the port (0 when none is written).
std::optional<std::pair<std::string, int>> splitAuthority(std::string_view authority) {
  std::string_view host = authority, port;
  if (authority.starts_with('[')) {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    host = authority.substr(0, close + 1);
    const std::string_view rest = authority.substr(close + 1);
    if (!rest.empty() && !rest.starts_with(':')) return std::nullopt;
    if (!rest.empty()) port = rest.substr(1);
  } else if (const std::size_t colon = authority.rfind(':'); colon != std::string_view::npos) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
  }
  int number = 0;
  if (!port.empty()) {
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), number);
    if (ec != std::errc() || end != port.data() + port.size() || number <= 0 || number > 65535) return std::nullopt;
  }
  if (host.empty()) return std::nullopt;
  return std::pair{std::string(host), number};
}

// A loopback IP literal or localhost: not a name a DNS-rebinding page could point here.
bool isLoopbackLiteral(const std::string& host) {
  if (host == "localhost" || host == "[::1]") return true;
  if (!host.starts_with("127.")) return false;
  return std::ranges::all_of(host, [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.'; });
}

bool isJson(std::string_view contentType) {
  const std::string_view type = contentType.substr(0, contentType.find(';'));
  std::string lower(type);
  std::ranges::transform(lower, lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  while (!lower.empty() && lower.back() == ' ') lower.pop_back();
  return lower == "application/json";
}

std::string base64(std::span<const unsigned char> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned n = unsigned(bytes[i]) << 16 | (i + 1 < bytes.size() ? unsigned(bytes[i + 1]) << 8 : 0) |
                       (i + 2 < bytes.size() ? unsigned(bytes[i + 2]) : 0);
    out += kAlphabet[n >> 18 & 63];
    out += kAlphabet[n >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

bool changesSomething(const std::string& method) { return method != "GET" && method != "HEAD" && method != "OPTIONS"; }

}  // namespace

std::optional<HttpError> checkKioskRequest(const HttpRequest& request, int port) {
  const std::string& host = request.header("host");
  if (host.empty()) return HttpError{400, "bad_request", "Host: required"};
  const auto authority = splitAuthority(host);
  if (!authority || !isLoopbackLiteral(authority->first) ||
      (authority->second != port && !(authority->second == 0 && port == 80)))
    return HttpError{403, "host_not_allowed",
                     "this listener answers the station's own screen only: Host must be 127.0.0.1:" +
                         std::to_string(port) + " or localhost:" + std::to_string(port)};
  if (changesSomething(request.method)) {
    const std::string& origin = request.header("origin");
    if (!origin.empty() && origin != "http://" + host)
      return HttpError{403, "origin_not_allowed",
                       "a request that changes something must come from the station's own page"};
    if (request.header("sec-fetch-site") == "cross-site")
      return HttpError{403, "origin_not_allowed",
                       "a request that changes something must come from the station's own page"};
    if (!request.body.empty() && !isJson(request.header("content-type")))
      return HttpError{415, "unsupported_media_type", "a request body must be JSON: Content-Type: application/json"};
  }
  return std::nullopt;
}

std::optional<HttpError> checkDownloadsRequest(const HttpRequest& request,
                                               const std::vector<std::string>& authorities) {
  if (authorities.empty()) return std::nullopt;
  std::string host = request.header("host");
  std::ranges::transform(host, host.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (std::ranges::find(authorities, host) != authorities.end()) return std::nullopt;
  return HttpError{421, "host_not_allowed", "this station's download links are at " + authorities.front()};
}

void addSecurityHeaders(HttpResponse& response, bool overTls) {
  if (!response.findHeader("Content-Security-Policy"))
    response.setHeader("Content-Security-Policy",
                       "default-src 'none'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'");
  response.setHeader("X-Content-Type-Options", "nosniff");
  response.setHeader("Referrer-Policy", "no-referrer");
  response.setHeader("X-Frame-Options", "DENY");
  response.setHeader("Cross-Origin-Opener-Policy", "same-origin");
  response.setHeader("Cross-Origin-Resource-Policy", "same-origin");
  response.setHeader("Permissions-Policy", "camera=(), microphone=(), geolocation=(), payment=(), usb=()");
  // A body, measurements or a token is nobody's to cache; the UI's own files revalidate.
  if (!response.findHeader("Cache-Control")) response.setHeader("Cache-Control", "no-store");
  if (overTls) response.setHeader("Strict-Transport-Security", "max-age=31536000");
}

std::string cspHashSource(std::string_view inlineText) {
  const std::string hex = sha256Hex(std::as_bytes(std::span(inlineText.data(), inlineText.size())));
  std::vector<unsigned char> digest(hex.size() / 2);
  for (std::size_t i = 0; i < digest.size(); ++i)
    std::from_chars(hex.data() + 2 * i, hex.data() + 2 * i + 2, digest[i], 16);
  return "'sha256-" + base64(digest) + "'";
}

}  // namespace scanstation::server
