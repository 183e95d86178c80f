#pragma once
// The HTTP API v1 and the UI's files, on two listeners (http_server.hpp): the kiosk's, on loopback,
// for the station's own screen (the API, the event streams, the UI's files), and, when download
// links are on, the links' own on the shop's network (GET /share/ only, over HTTPS, with its own
// small pool and per-address cap), so that nothing from the network can starve the kiosk.
//
// Each endpoint is described once, in one table (apiEndpoints()): method, path, who may call
// it. The table drives the routing, the access checks, the 405 answers for other methods, and
// the test that holds docs/api/openapi.json to it. Errors are JSON,
// {"error": {"code": "...", "message": "..."}}, with the status that says what went wrong; no
// error repeats what the request sent, and a 500 says only that the log has the details.

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/server/config.hpp"
#include "scanstation/server/event_bus.hpp"
#include "scanstation/server/garment_service.hpp"
#include "scanstation/server/http_server.hpp"
#include "scanstation/server/scan_service.hpp"
#include "scanstation/server/store.hpp"

namespace scanstation::server {

enum class Access {
  Public,     // the kiosk and anyone on the listening interface
  ScanOwner,  // the customer's token of that scan (Authorization: Bearer), or the operator's
  Operator,   // the operator's token
  ShareLink,  // a download link's secret, in the path (/share/{token}): what a phone was given
};

struct EndpointInfo {
  std::string method;  // GET, POST, PATCH, DELETE
  std::string path;    // as in the OpenAPI document: /api/v1/scans/{id}
  Access access = Access::Public;
};

const std::vector<EndpointInfo>& apiEndpoints();

struct HttpOptions {
  ListenAddress listen;                   // the kiosk's (loopback)
  std::size_t maxRequestBytes = 4 << 20;  // a sketch of 100,000 points with times and pressures
  std::filesystem::path uiFolder;
  std::string operatorToken;
  DownloadsConfig downloads;       // the links' listener, if on
  std::optional<TlsIdentity> tls;  // its certificate and key, when it speaks TLS itself
};

class HttpApi {
 public:
  // Listens (port 0: any free one) and serves, on threads of its own, until stop().
  static Result<std::unique_ptr<HttpApi>> start(const HttpOptions& options, ScanService& scans,
                                                GarmentService& garments, Store& store, EventBus& events);
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  int port() const;  // the kiosk's listener's
  std::optional<int> downloadsPort() const;
  // Whether the kiosk's listener answers its status within `timeout`, asked as the kiosk asks it
  // (the watchdog's check of the HTTP side).
  bool answers(std::chrono::milliseconds timeout) const;
  // Stops accepting and lets the requests in flight end (close the event bus first, so that the
  // event streams end).
  void stop();

 private:
  struct Impl;
  friend const std::vector<EndpointInfo>& apiEndpoints();  // reads the table inside Impl
  explicit HttpApi(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanstation::server
