#pragma once
// One HTTP listener, served by GNU libmicrohttpd (kept inside http_server.cpp), in the daemon's own
// small request and response types. It enforces what a hostile client could otherwise abuse, before
// any handler runs: the request line and headers fit in a fixed memory pool per connection (longer
// ones get 414 or 431), a body needs a Content-Length within the limit (chunked uploads 411, larger
// ones 413, content encodings 415: nothing is inflated), connections are capped in all and per
// address, and an idle connection is closed after its timeout.
//
// Why libmicrohttpd and not cpp-httplib (docs/security.md): httplib 0.11, as Debian ships it, gives
// every connection a thread of a fixed pool (70 clients sending a byte at a time stalled the kiosk
// for 15 s), reads chunked and gzip bodies without a limit, has no bound on header lines or their
// count, and calls its error handler outside its try/catch. libmicrohttpd bounds all of these by
// options, serves slow clients from one epoll thread, and speaks TLS (GnuTLS) for the download links.
//
// Threads: a PerConnection listener runs each connection on a thread of its own (handlers may block:
// a garment fit, an event stream); a Pool listener serves every connection from a few epoll threads
// (handlers must be quick). Handlers run on those threads; one that throws answers 500.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/server/config.hpp"

namespace scanstation::server {

struct HttpRequest {
  std::string method;                          // GET, HEAD, POST, ...
  std::string path;                            // percent-decoded, without the query
  std::map<std::string, std::string> headers;  // names in lower case
  std::map<std::string, std::string> query;
  std::string body;
  std::string remoteAddress;  // the peer's IP address, as text
  bool overTls = false;

  // The header's value; empty when absent.
  const std::string& header(const std::string& lowerCaseName) const;
};

struct HttpResponse {
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  // A file sent as it is (opened by the handler; the server closes it), instead of the body.
  int fileDescriptor = -1;
  std::uint64_t fileSize = 0;
  // Chunks of a body of unknown length (an event stream) until it gives none; PerConnection only.
  std::function<std::optional<std::string>()> stream;

  void setHeader(std::string name, std::string value);
  void setContent(std::string content, std::string contentType);
  const std::string* findHeader(std::string_view name) const;
};

using HttpHandler = std::function<HttpResponse(const HttpRequest&)>;
// What the server refused by itself (a body too large, a content encoding): the status and the
// reason, which the handler's owner turns into its own error form.
using HttpRefusal = std::function<HttpResponse(int status, const std::string& code, const std::string& message)>;

struct TlsIdentity {
  std::string certificatePem;
  std::string keyPem;
};

struct ListenerOptions {
  enum class Threads { PerConnection, Pool };
  std::string name;  // for the log: "kiosk", "downloads"
  ListenAddress address;
  Threads threads = Threads::PerConnection;
  unsigned poolThreads = 2;
  unsigned maxConnections = 128;
  unsigned maxConnectionsPerAddress = 0;  // 0: no cap of its own
  unsigned idleTimeoutSeconds = 30;
  std::size_t connectionMemoryBytes = 64 * 1024;  // the request line and headers live in it
  std::size_t maxBodyBytes = 4 << 20;
  bool acceptsBodies = true;  // false: a request with a body is refused (405) before it is read
  std::optional<TlsIdentity> tls;
};

class HttpServer {
 public:
  // Binds (port 0: any free one) and serves at once.
  static Result<std::unique_ptr<HttpServer>> start(ListenerOptions options, HttpHandler handler, HttpRefusal refusal);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  // Whether GET `path` on this listener answers 200 within `timeout`, asked over a connection of
  // its own like any client's (plain HTTP only): the watchdog's look at the listener.
  bool answers(const std::string& path, std::chrono::milliseconds timeout) const;
  // Stops accepting and waits for the requests in flight (close the event bus first, so that event
  // streams end).
  void stop();

  struct Impl;

 private:
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scanstation::server
