#pragma once
// The HTTP API v1 and the UI's files, served by cpp-httplib (kept inside http_api.cpp).
//
// Each endpoint is described once, in one table (apiEndpoints()): method, path, who may call
// it. The table drives the routing, the access checks, the 405 answers for other methods, and
// the test that holds docs/api/openapi.json to it. Errors are JSON,
// {"error": {"code": "...", "message": "..."}}, with the status that says what went wrong.

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scanstation/server/config.hpp"
#include "scanstation/server/event_bus.hpp"
#include "scanstation/server/garment_service.hpp"
#include "scanstation/server/scan_service.hpp"
#include "scanstation/server/store.hpp"

namespace scanstation::server {

enum class Access {
  Public,    // the kiosk and anyone on the listening interface
  ScanOwner, // the customer's token of that scan (Authorization: Bearer), or the operator's
  Operator,  // the operator's token
  ShareLink, // a download link's secret, in the path (/share/{token}): what a phone was given
};

struct EndpointInfo {
  std::string method;  // GET, POST, PATCH, DELETE
  std::string path;    // as in the OpenAPI document: /api/v1/scans/{id}
  Access access = Access::Public;
};

const std::vector<EndpointInfo>& apiEndpoints();

struct HttpOptions {
  ListenAddress listen;
  std::size_t maxRequestBytes = 4 << 20;  // a sketch of 100,000 points with times and pressures
  std::filesystem::path uiFolder;
  std::string operatorToken;
  bool apiFromNetwork = false;  // else from the network only download links answer
  std::string shareHost;        // empty: no download links
  std::chrono::seconds shareLinkLifetime{15 * 60};
};

class HttpApi {
 public:
  // Binds the listening socket (port 0: any free one); requests wait in its backlog until start().
  static Result<std::unique_ptr<HttpApi>> bind(const HttpOptions& options, ScanService& scans, GarmentService& garments,
                                               Store& store, EventBus& events);
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  int port() const;
  // Serves on threads of its own until stop().
  void start();
  // Stops accepting, lets the requests in flight end (close the event bus first, so that the
  // event streams end), and joins the threads.
  void stop();

 private:
  struct Impl;
  friend const std::vector<EndpointInfo>& apiEndpoints();  // reads the table inside Impl
  explicit HttpApi(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanstation::server
