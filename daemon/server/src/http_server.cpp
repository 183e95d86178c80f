#include "scanstation/server/http_server.hpp"

#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "scanstation/common/logging.hpp"

namespace scanstation::server {
namespace {

constexpr unsigned kListenBacklog = 256;
constexpr std::size_t kStreamBlockBytes = 4096;
// Headers that must not come twice: which of the two counts differs between a proxy and us
// (request smuggling, a second Host to get past the host check).
constexpr std::string_view kSingleHeaders[] = {"host",   "authorization",     "content-length",  "content-type",
                                               "origin", "transfer-encoding", "content-encoding"};

std::string lowerCase(std::string_view text) {
  std::string out(text);
  std::ranges::transform(out, out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}

std::string addressText(const sockaddr* address) {
  char text[INET6_ADDRSTRLEN] = "";
  if (address == nullptr) return "";
  if (address->sa_family == AF_INET)
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(address)->sin_addr, text, sizeof text);
  else if (address->sa_family == AF_INET6)
    ::inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6*>(address)->sin6_addr, text, sizeof text);
  return text;
}

// A request being received: what the access handler has of it between its calls.
struct PendingRequest {
  HttpRequest request;
  bool duplicateHeader = false;
};

MHD_Result collectHeader(void* cls, MHD_ValueKind, const char* key, size_t keySize, const char* value,
                         size_t valueSize) {
  auto& pending = *static_cast<PendingRequest*>(cls);
  const std::string name = lowerCase(std::string_view(key, keySize));
  const auto [at, inserted] =
      pending.request.headers.try_emplace(name, value ? std::string(value, valueSize) : std::string());
  if (!inserted && std::ranges::find(kSingleHeaders, name) != std::end(kSingleHeaders)) pending.duplicateHeader = true;
  return MHD_YES;
}

MHD_Result collectArgument(void* cls, MHD_ValueKind, const char* key, size_t keySize, const char* value,
                           size_t valueSize) {
  auto& query = *static_cast<std::map<std::string, std::string>*>(cls);
  query.try_emplace(std::string(key, keySize), value ? std::string(value, valueSize) : std::string());
  return MHD_YES;
}

// An event stream's chunks, handed to libmicrohttpd as it asks for them.
struct StreamSource {
  std::function<std::optional<std::string>()> next;
  std::string pending;
  std::size_t sent = 0;
};

ssize_t readStream(void* cls, uint64_t, char* buffer, size_t max) {
  auto& source = *static_cast<StreamSource*>(cls);
  try {
    // Never 0: with internal polling, libmicrohttpd would call again at once (a busy loop).
    while (source.sent == source.pending.size()) {
      auto chunk = source.next();
      if (!chunk) return MHD_CONTENT_READER_END_OF_STREAM;
      source.pending = std::move(*chunk);
      source.sent = 0;
    }
  } catch (const std::exception& e) {
    logger("http")->error("event stream: {}", e.what());
    return MHD_CONTENT_READER_END_WITH_ERROR;
  }
  const std::size_t n = std::min(max, source.pending.size() - source.sent);
  std::memcpy(buffer, source.pending.data() + source.sent, n);
  source.sent += n;
  return ssize_t(n);
}

void freeStream(void* cls) { delete static_cast<StreamSource*>(cls); }
void freeBody(void* cls) { delete static_cast<std::string*>(cls); }

MHD_Response* makeResponse(HttpResponse& response) {
  if (response.fileDescriptor >= 0) {
    MHD_Response* made = MHD_create_response_from_fd64(response.fileSize, response.fileDescriptor);
    if (made == nullptr) ::close(response.fileDescriptor);
    response.fileDescriptor = -1;  // the response owns it now
    return made;
  }
  if (response.stream) {
    auto* source = new StreamSource{std::move(response.stream), {}, 0};
    MHD_Response* made =
        MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, kStreamBlockBytes, readStream, source, freeStream);
    if (made == nullptr) delete source;
    return made;
  }
  auto* body = new std::string(std::move(response.body));
  MHD_Response* made =
      MHD_create_response_from_buffer_with_free_callback_cls(body->size(), body->data(), freeBody, body);
  if (made == nullptr) delete body;
  return made;
}

}  // namespace

const std::string& HttpRequest::header(const std::string& lowerCaseName) const {
  static const std::string kNone;
  const auto found = headers.find(lowerCaseName);
  return found == headers.end() ? kNone : found->second;
}

void HttpResponse::setHeader(std::string name, std::string value) {
  for (auto& [n, v] : headers)
    if (lowerCase(n) == lowerCase(name)) {
      v = std::move(value);
      return;
    }
  headers.emplace_back(std::move(name), std::move(value));
}

void HttpResponse::setContent(std::string content, std::string contentType) {
  body = std::move(content);
  setHeader("Content-Type", std::move(contentType));
}

const std::string* HttpResponse::findHeader(std::string_view name) const {
  for (const auto& [n, v] : headers)
    if (lowerCase(n) == lowerCase(name)) return &v;
  return nullptr;
}

struct HttpServer::Impl {
  ListenerOptions options;
  HttpHandler handler;
  HttpRefusal refusal;
  MHD_Daemon* daemon = nullptr;
  int port = 0;

  // What the listener refuses before reading a body; nothing when the request may go on.
  std::optional<HttpResponse> refuseEarly(const PendingRequest& pending) const {
    const HttpRequest& request = pending.request;
    if (pending.duplicateHeader)
      return refusal(400, "bad_request",
                     "a header that may come once came twice (Host, Authorization, Content-*, Origin)");
    const bool hasBody = request.headers.contains("content-length") || request.headers.contains("transfer-encoding");
    const bool safeMethod = request.method == "GET" || request.method == "HEAD";
    if (!options.acceptsBodies && !safeMethod)
      return refusal(405, "method_not_allowed", "this listener answers GET only (download links)");
    if (request.headers.contains("content-encoding"))
      return refusal(415, "encoding_not_accepted",
                     "request bodies are taken as they are: no Content-Encoding (gzip, br, ...)");
    if (request.headers.contains("transfer-encoding"))
      return refusal(411, "length_required", "a request body needs a Content-Length (chunked uploads are not taken)");
    if (!hasBody) return std::nullopt;
    const std::string& length = request.header("content-length");
    std::uint64_t bytes = 0;
    const auto [end, ec] = std::from_chars(length.data(), length.data() + length.size(), bytes);
    if (length.empty() || ec != std::errc() || end != length.data() + length.size())
      return refusal(400, "bad_request", "Content-Length: not a number of bytes");
    const std::size_t limit = options.acceptsBodies ? options.maxBodyBytes : 0;
    if (bytes > limit)
      return refusal(413, "payload_too_large",
                     "the request's body is over this station's limit of " + std::to_string(limit) + " bytes");
    return std::nullopt;
  }

  HttpResponse handle(const HttpRequest& request) const {
    try {
      return handler(request);
    } catch (const std::exception& e) {
      // The text may hold what the request sent: the log keeps it, the answer does not.
      logger("http")->error("{}: {} request failed: {}", options.name, request.method, e.what());
    } catch (...) {
      logger("http")->error("{}: {} request failed: an unknown exception", options.name, request.method);
    }
    return refusal(500, "internal", "the request failed inside the daemon; the station's log has the details");
  }

  MHD_Result queue(MHD_Connection* connection, HttpResponse response) const {
    MHD_Response* made = makeResponse(response);
    if (made == nullptr) return MHD_NO;
    for (const auto& [name, value] : response.headers)
      if (MHD_add_response_header(made, name.c_str(), value.c_str()) == MHD_NO)
        logger("http")->warn("{}: header {} not sent (not a valid header value)", options.name, name);
    const MHD_Result queued = MHD_queue_response(connection, unsigned(response.status), made);
    MHD_destroy_response(made);
    return queued;
  }

  MHD_Result onRequest(MHD_Connection* connection, const char* url, const char* method, const char* upload,
                       size_t* uploadSize, void** state) {
    if (*state == nullptr) {
      auto pending = std::make_unique<PendingRequest>();
      HttpRequest& request = pending->request;
      request.method = method;
      request.path = url;
      request.overTls = options.tls.has_value();
      MHD_get_connection_values_n(connection, MHD_HEADER_KIND, collectHeader, pending.get());
      MHD_get_connection_values_n(connection, MHD_GET_ARGUMENT_KIND, collectArgument, &request.query);
      if (const MHD_ConnectionInfo* info = MHD_get_connection_info(connection, MHD_CONNECTION_INFO_CLIENT_ADDRESS))
        request.remoteAddress = addressText(info->client_addr);
      auto refused = refuseEarly(*pending);
      *state = pending.release();                                  // freed when the request completes
      if (refused) return queue(connection, std::move(*refused));  // the body, if any, is never read
      return MHD_YES;
    }
    auto& pending = *static_cast<PendingRequest*>(*state);
    if (*uploadSize > 0) {
      // Content-Length was checked against the limit; this holds even if it lied.
      if (pending.request.body.size() + *uploadSize > options.maxBodyBytes) return MHD_NO;
      pending.request.body.append(upload, *uploadSize);
      *uploadSize = 0;
      return MHD_YES;
    }
    return queue(connection, handle(pending.request));
  }
};

namespace {

MHD_Result accessHandler(void* cls, MHD_Connection* connection, const char* url, const char* method, const char*,
                         const char* upload, size_t* uploadSize, void** state) {
  return static_cast<HttpServer::Impl*>(cls)->onRequest(connection, url, method, upload, uploadSize, state);
}

void requestCompleted(void*, MHD_Connection*, void** state, MHD_RequestTerminationCode) {
  delete static_cast<PendingRequest*>(*state);
  *state = nullptr;
}

void logFromLibrary(void* cls, const char* format, va_list arguments) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, arguments);
  std::string line(text);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  logger("http")->debug("{}: {}", *static_cast<const std::string*>(cls), line);
}

// The socket address of a listen address: an IP address (or localhost), never a name to resolve.
Result<std::pair<sockaddr_storage, bool>> socketAddress(const ListenAddress& address) {
  std::string host = address.host;
  if (host.starts_with('[') && host.ends_with(']')) host = host.substr(1, host.size() - 2);
  if (host == "localhost") host = "127.0.0.1";
  sockaddr_storage storage{};
  auto* v4 = reinterpret_cast<sockaddr_in*>(&storage);
  if (::inet_pton(AF_INET, host.c_str(), &v4->sin_addr) == 1) {
    v4->sin_family = AF_INET;
    v4->sin_port = htons(std::uint16_t(address.port));
    return std::pair{storage, false};
  }
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&storage);
  if (::inet_pton(AF_INET6, host.c_str(), &v6->sin6_addr) == 1) {
    v6->sin6_family = AF_INET6;
    v6->sin6_port = htons(std::uint16_t(address.port));
    return std::pair{storage, true};
  }
  return fail(ErrorCode::InvalidInput, "listen address '" + address.host + "': expected an IP address (or localhost)");
}

}  // namespace

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

HttpServer::~HttpServer() { stop(); }

Result<std::unique_ptr<HttpServer>> HttpServer::start(ListenerOptions options, HttpHandler handler,
                                                      HttpRefusal refusal) {
  auto address = socketAddress(options.address);
  if (!address) return fail(address.error().context(options.name));
  if (options.tls && MHD_is_feature_supported(MHD_FEATURE_TLS) != MHD_YES)
    return fail(ErrorCode::Unsupported, options.name + ": this build of libmicrohttpd has no TLS");
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->handler = std::move(handler);
  impl->refusal = std::move(refusal);
  const ListenerOptions& o = impl->options;

  unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_ERROR_LOG;
  flags |= o.threads == ListenerOptions::Threads::PerConnection ? unsigned(MHD_USE_THREAD_PER_CONNECTION | MHD_USE_POLL)
                                                                : unsigned(MHD_USE_EPOLL);
  if (address->second) flags |= MHD_USE_IPv6;
  if (o.tls) flags |= MHD_USE_TLS;
  std::vector<MHD_OptionItem> items = {
      {MHD_OPTION_SOCK_ADDR, 0, &address->first},
      {MHD_OPTION_CONNECTION_MEMORY_LIMIT, intptr_t(o.connectionMemoryBytes), nullptr},
      {MHD_OPTION_CONNECTION_LIMIT, intptr_t(o.maxConnections), nullptr},
      {MHD_OPTION_PER_IP_CONNECTION_LIMIT, intptr_t(o.maxConnectionsPerAddress), nullptr},
      {MHD_OPTION_CONNECTION_TIMEOUT, intptr_t(o.idleTimeoutSeconds), nullptr},
      {MHD_OPTION_LISTEN_BACKLOG_SIZE, intptr_t(kListenBacklog), nullptr},
      // Refuses what a lenient parser would guess at (spaces in the URL, bare LF line ends).
      {MHD_OPTION_STRICT_FOR_CLIENT, 1, nullptr},
      {MHD_OPTION_NOTIFY_COMPLETED, intptr_t(requestCompleted), nullptr},
      {MHD_OPTION_EXTERNAL_LOGGER, intptr_t(logFromLibrary), const_cast<std::string*>(&o.name)},
  };
  if (o.threads == ListenerOptions::Threads::Pool)
    items.push_back({MHD_OPTION_THREAD_POOL_SIZE, intptr_t(std::max(1u, o.poolThreads)), nullptr});
  if (o.tls) {
    items.push_back({MHD_OPTION_HTTPS_MEM_KEY, 0, const_cast<char*>(o.tls->keyPem.c_str())});
    items.push_back({MHD_OPTION_HTTPS_MEM_CERT, 0, const_cast<char*>(o.tls->certificatePem.c_str())});
    items.push_back({MHD_OPTION_HTTPS_PRIORITIES, 0, const_cast<char*>("NORMAL:-VERS-ALL:+VERS-TLS1.3:+VERS-TLS1.2")});
  }
  items.push_back({MHD_OPTION_END, 0, nullptr});

  impl->daemon = MHD_start_daemon(flags, std::uint16_t(o.address.port), nullptr, nullptr, accessHandler, impl.get(),
                                  MHD_OPTION_ARRAY, items.data(), MHD_OPTION_END);
  if (impl->daemon == nullptr)
    return fail(ErrorCode::Io, o.name + ": cannot listen on " + o.address.host + ":" + std::to_string(o.address.port) +
                                   (o.tls ? " with TLS (is the certificate and key a matching PEM pair?)"
                                          : " (in use, or not an address of this machine?)"));
  const MHD_DaemonInfo* bound = MHD_get_daemon_info(impl->daemon, MHD_DAEMON_INFO_BIND_PORT);
  impl->port = bound ? bound->port : o.address.port;
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

int HttpServer::port() const { return impl_->port; }

bool HttpServer::answers(const std::string& path, std::chrono::milliseconds timeout) const {
  ListenAddress address = impl_->options.address;
  address.port = impl_->port;
  auto socketAt = socketAddress(address);
  if (!socketAt || impl_->options.tls) return false;
  const int fd = ::socket(socketAt->second ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return false;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // Waits for the socket to be ready for `events` until the deadline.
  auto ready = [&](short events) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd, events, 0};
    return left.count() > 0 && ::poll(&p, 1, int(left.count())) == 1 && (p.revents & events);
  };
  const socklen_t length = socketAt->second ? sizeof(sockaddr_in6) : sizeof(sockaddr_in);
  bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&socketAt->first), length) == 0 ||
            (errno == EINPROGRESS && ready(POLLOUT));
  const std::string host = address.host.find(':') != std::string::npos && !address.host.starts_with('[')
                               ? "[" + address.host + "]"
                               : address.host;
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: " + host + ":" + std::to_string(address.port) +
                              "\r\nConnection: close\r\n\r\n";
  ok = ok && ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) == ssize_t(request.size());
  std::string reply;
  char buffer[64];
  while (ok && reply.size() < 12 && ready(POLLIN)) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    reply.append(buffer, std::size_t(n));
  }
  ::close(fd);
  return ok && reply.starts_with("HTTP/1.1 200");
}

void HttpServer::stop() {
  if (impl_ && impl_->daemon) {
    MHD_stop_daemon(impl_->daemon);
    impl_->daemon = nullptr;
  }
}

}  // namespace scanstation::server
