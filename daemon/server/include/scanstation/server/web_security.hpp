#pragma once
// The web's rules of who may ask what, applied to every request before its route, and the headers
// every answer carries. The kiosk's listener answers the station's own browser only: its Host must
// be a loopback address with the listener's port (a DNS-rebinding page names another host), a
// request that changes something must not come from another origin (Origin, Sec-Fetch-Site), and a
// body must be JSON (a cross-site form or no-cors fetch can only send text/plain and form types).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/server/http_server.hpp"

namespace scanstation::server {

// An answer the API gives as its error form, {"error": {"code", "message"}}.
struct HttpError {
  int status = 500;
  std::string code;
  std::string message;
};

// What stops a request on the kiosk's listener (bound to loopback, `port`), if anything.
std::optional<HttpError> checkKioskRequest(const HttpRequest& request, int port);
// What stops a request on the download links' listener: a Host other than `authorities`
// ("booth-2.local:8443", as the links name it), when any are given.
std::optional<HttpError> checkDownloadsRequest(const HttpRequest& request, const std::vector<std::string>& authorities);

// nosniff, no referrer, no framing, same-origin isolation, no caching of anything personal, a
// Content-Security-Policy unless the answer has its own (the UI's pages do), and HSTS over TLS.
void addSecurityHeaders(HttpResponse& response, bool overTls);

// 'sha256-BASE64' of an inline script or style, as a Content-Security-Policy source allows it.
std::string cspHashSource(std::string_view inlineText);

}  // namespace scanstation::server
