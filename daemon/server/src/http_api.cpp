#include "scanstation/server/http_api.hpp"

#include <httplib.h>
#include <sys/socket.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "scanstation/common/files.hpp"
#include "scanstation/common/json_fields.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/server/access.hpp"
#include "scanstation/server/share_links.hpp"
#include "scanstation/server/share_page.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

// httplib gives each open connection a thread: every event stream and every idle keep-alive
// connection holds one. Enough for the kiosk, operators and the load benchmark's 55 clients.
constexpr std::size_t kServerThreads = 64;
constexpr auto kEventStreamPing = std::chrono::seconds(1);
constexpr const char* kIdPattern = "([^/]+)";
// Where download links live: outside the API, as what a phone opens (the table's /share/ routes).
constexpr std::string_view kSharePrefix = "/share/";
constexpr const char* kGarmentIdPattern = "([^/.]+)";  // no dot: {gid}.glb is a path of its own

// httplib 0.11 listens with a backlog of 5: a burst of new connections (clients reconnecting
// after a keep-alive ends, a kiosk and its viewers at once) overflows it, and each connection
// dropped from it costs its client a 1 s SYN retry. The listening socket is protected in
// httplib::Server, so a subclass widens the backlog once the socket is bound.
class StationServer : public httplib::Server {
 public:
  void widenBacklog() { ::listen(svr_sock_, kListenBacklog); }

 private:
  static constexpr int kListenBacklog = 256;
};

struct HttpError {
  int status = 500;
  std::string code;
  std::string message;
};

void sendJson(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void sendError(Response& res, const HttpError& error) {
  sendJson(res, error.status, {{"error", {{"code", error.code}, {"message", error.message}}}});
  if (error.status == 401) res.set_header("WWW-Authenticate", "Bearer");
}

// A path as the log may keep it: a download link's secret is as good as the files it opens, and
// only digests of it are kept.
std::string loggablePath(const std::string& path) {
  if (!path.starts_with(kSharePrefix)) return path;
  const std::size_t end = path.find('/', kSharePrefix.size());
  return std::string(kSharePrefix) + "<link>" + (end == std::string::npos ? std::string() : path.substr(end));
}

HttpError httpError(const Error& error) {
  switch (error.code) {
    case ErrorCode::NotFound: return {404, "not_found", error.message};
    case ErrorCode::InvalidState: return {409, "conflict", error.message};
    case ErrorCode::InvalidInput: return {400, "bad_request", error.message};
    default: return {500, "internal", error.message};
  }
}

// What httplib answers on its own (no route, a body over the limit, a request it cannot
// parse), in the API's error form.
HttpError statusError(int status, const Request& req) {
  switch (status) {
    case 400: return {400, "bad_request", "the request could not be parsed"};
    case 404: return {404, "not_found", "no such resource: " + req.path};
    case 413: return {413, "payload_too_large", "the request's body is over this station's limit"};
    case 414: return {414, "uri_too_long", "the request's URI is too long"};
    default: return {status, "http_" + std::to_string(status), "request failed with status " + std::to_string(status)};
  }
}

// A garment request the library refuses (an unknown pattern or parameter, a value out of range,
// a stroke that misses the body, a change of the other kind of garment's: moves of a pattern
// garment, params of a sketched one) is well-formed but cannot be made: 422, with what was wrong.
HttpError garmentError(const Error& error) {
  if (error.code == ErrorCode::InvalidInput) return {422, "invalid_garment", error.message};
  return httpError(error);
}

// [x, y], or nothing when it is not a pair of numbers (the caller says where it was).
std::optional<body::Point2> pointFromJson(const nlohmann::json& p) {
  const auto coordinate = [&](std::size_t i) { return p[i].is_number() && std::abs(p[i].get<double>()) <= double(std::numeric_limits<float>::max()); };
  if (!p.is_array() || p.size() != 2 || !coordinate(0) || !coordinate(1)) return std::nullopt;
  return body::Point2(p[0].get<float>(), p[1].get<float>());
}

Result<std::vector<body::Point2>> strokeFromJson(const std::string& edge, const nlohmann::json& points) {
  const std::string what = "strokes." + edge + ": must be a list of points [x, y] (front view, mm)";
  if (!points.is_array() || points.empty()) return fail(ErrorCode::InvalidInput, what);
  std::vector<body::Point2> stroke;
  for (const nlohmann::json& p : points) {
    auto point = pointFromJson(p);
    if (!point) return fail(ErrorCode::InvalidInput, what);
    stroke.push_back(*point);
  }
  return stroke;
}

// A strokes document ("scanstation-strokes"), checked by the garment core, which names where in it a fault is.
Result<garment::Sketch> sketchFromJson(const nlohmann::json& document) {
  if (!document.is_object())
    return fail(ErrorCode::InvalidInput, "strokes: must be a strokes document {\"format\": \"scanstation-strokes\", \"version\": 1, ...}");
  auto sketch = garment::parseSketch(document.dump());
  // Whatever the core calls it (an unknown version is Unsupported), a document it refuses is a malformed request.
  if (!sketch) return fail(ErrorCode::InvalidInput, "strokes: " + sketch.error().message);
  return sketch;
}

// [{"curve": I, "point": K, "to": [x, y]}, ...]
Result<std::vector<ControlMove>> movesFromJson(const nlohmann::json& moves) {
  const std::string what = "must be a list of {\"curve\": INDEX, \"point\": INDEX, \"to\": [x, y]}";
  if (!moves.is_array()) return fail(ErrorCode::InvalidInput, "moves: " + what);
  std::vector<ControlMove> out;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const nlohmann::json& m = moves[i];
    const std::string where = "moves[" + std::to_string(i) + "]: ";
    if (!m.is_object() || m.size() != 3 || !m.contains("curve") || !m.contains("point") || !m.contains("to"))
      return fail(ErrorCode::InvalidInput, where + what);
    if (!m["curve"].is_number_unsigned() || !m["point"].is_number_unsigned())
      return fail(ErrorCode::InvalidInput, where + "curve and point must be indices (whole numbers from 0)");
    auto to = pointFromJson(m["to"]);
    if (!to) return fail(ErrorCode::InvalidInput, where + "to: must be a point [x, y] (front view, mm)");
    out.push_back({m["curve"].get<std::size_t>(), m["point"].get<std::size_t>(), *to});
  }
  return out;
}

// Which garments a request's body may describe: a new one of either kind (where "strokes" without
// a pattern is a sketch's strokes document), or a change of an existing one (where it is length strokes).
enum class GarmentBody { New, Change };

// {"pattern": NAME, "params": {NAME: NUMBER}, "strokes": {EDGE: [[x, y], ...]}, "over": GID} for a
// pattern garment; {"strokes": DOCUMENT, "moves": [...], "tension": T, "density": D, "over": GID}
// for a sketched one; "colour": "#rrggbb" or null for either. Each field optional here (the handler
// and the service say which they need); a malformed one is a 400.
Result<GarmentRequest> garmentRequestFromJson(const std::string& text, GarmentBody kind) {
  auto parsed = parseJson(text);
  if (!parsed) return fail(parsed.error().context("the body"));
  const nlohmann::json& body = *parsed;
  if (!body.is_object())
    return fail(ErrorCode::InvalidInput, "the body must be a JSON object: {\"pattern\": NAME, \"params\": {...}} or {\"strokes\": {...}}");
  const bool sketchDocument = kind == GarmentBody::New && !body.contains("pattern");
  GarmentRequest request;
  for (const auto& [key, value] : body.items()) {
    if (key == "pattern" || key == "over") {
      if (!value.is_string()) return fail(ErrorCode::InvalidInput, key + ": must be a string");
      (key == "pattern" ? request.pattern : request.over) = value.get<std::string>();
    } else if (key == "params") {
      if (!value.is_object()) return fail(ErrorCode::InvalidInput, "params: must be an object of numbers");
      for (const auto& [name, number] : value.items()) {
        if (!number.is_number()) return fail(ErrorCode::InvalidInput, "params." + name + ": must be a number");
        request.parameters[name] = number.get<float>();
      }
    } else if (key == "strokes" && sketchDocument) {
      auto sketch = sketchFromJson(value);
      if (!sketch) return fail(sketch.error());
      request.sketch = std::move(*sketch);
    } else if (key == "strokes") {
      if (!value.is_object()) return fail(ErrorCode::InvalidInput, "strokes: must be an object, edge -> points");
      for (const auto& [edge, points] : value.items()) {
        auto stroke = strokeFromJson(edge, points);
        if (!stroke) return fail(stroke.error());
        request.strokes[edge] = std::move(*stroke);
      }
    } else if (key == "moves") {
      auto moves = movesFromJson(value);
      if (!moves) return fail(moves.error());
      request.moves = std::move(*moves);
    } else if (key == "colour") {
      // A colour of its own, or null: its pattern's own again.
      if (!value.is_null() && !(value.is_string() && linearColour(value.get<std::string>())))
        return fail(ErrorCode::InvalidInput, "colour: must be \"#rrggbb\" (sRGB, as CSS writes it) or null (the pattern's own)");
      request.colour = value.is_null() ? "" : value.get<std::string>();
    } else if (key == "tension" || key == "density") {
      if (!value.is_number()) return fail(ErrorCode::InvalidInput, key + ": must be a number");
      (key == "tension" ? request.tension : request.density) = value.get<float>();
    } else {
      return fail(ErrorCode::InvalidInput, "unknown field '" + key +
                                               "' (a garment takes pattern, params, strokes, over, colour; a sketched one strokes, moves, tension, density, over, colour)");
    }
  }
  return request;
}

// Who is calling, once the route's access check passed.
struct Caller {
  std::string actor;      // "public", "customer", "operator", "share-link"
  std::string scanId;     // the {id} of the path, when it has one (the scan of a {token})
  std::string garmentId;  // the {gid} of the path, when it has one
  std::int64_t linkEndsAtMs = 0;  // a share link's, Unix time
};

}  // namespace

struct HttpApi::Impl {
  using Handler = void (Impl::*)(const Request&, Response&, const Caller&);
  struct Route {
    EndpointInfo info;
    Handler handle;
  };

  HttpOptions options;
  ScanService& scans;
  GarmentService& garments;
  Store& store;
  EventBus& events;
  StationServer server;
  int port = 0;
  std::thread listener;

  ShareLinks shares;

  Impl(HttpOptions o, ScanService& s, GarmentService& g, Store& st, EventBus& e)
      : options(std::move(o)), scans(s), garments(g), store(st), events(e), shares(options.shareLinkLifetime, unixMillisecondsNow) {}

  // The one table of the API: every endpoint, who may call it, what answers it.
  static const std::vector<Route>& routes() {
    static const std::vector<Route> table = {
        {{"GET", "/api/v1/status", Access::Public}, &Impl::getStatus},
        {{"GET", "/api/v1/events", Access::Public}, &Impl::getEvents},
        {{"POST", "/api/v1/scans", Access::Public}, &Impl::postScan},
        {{"GET", "/api/v1/scans/{id}", Access::ScanOwner}, &Impl::getScan},
        {{"DELETE", "/api/v1/scans/{id}", Access::ScanOwner}, &Impl::deleteScan},
        {{"GET", "/api/v1/scans/{id}/measurements", Access::ScanOwner}, &Impl::getMeasurements},
        {{"GET", "/api/v1/scans/{id}/body.glb", Access::ScanOwner}, &Impl::getBodyGlb},
        {{"GET", "/api/v1/garments", Access::Public}, &Impl::getGarmentLibrary},
        {{"GET", "/api/v1/scans/{id}/garments", Access::ScanOwner}, &Impl::listGarments},
        {{"POST", "/api/v1/scans/{id}/garments", Access::ScanOwner}, &Impl::postGarment},
        {{"GET", "/api/v1/scans/{id}/garments/{gid}", Access::ScanOwner}, &Impl::getGarment},
        {{"PATCH", "/api/v1/scans/{id}/garments/{gid}", Access::ScanOwner}, &Impl::patchGarment},
        {{"DELETE", "/api/v1/scans/{id}/garments/{gid}", Access::ScanOwner}, &Impl::deleteGarment},
        {{"GET", "/api/v1/scans/{id}/garments/{gid}.glb", Access::ScanOwner}, &Impl::getGarmentGlb},
        {{"GET", "/api/v1/scans/{id}/scene.glb", Access::ScanOwner}, &Impl::getSceneGlb},
        {{"GET", "/api/v1/scans/{id}/scene.obj", Access::ScanOwner}, &Impl::getSceneObj},
        {{"GET", "/api/v1/scans/{id}/scene.mtl", Access::ScanOwner}, &Impl::getSceneMtl},
        {{"POST", "/api/v1/scans/{id}/share", Access::ScanOwner}, &Impl::postShare},
        {{"GET", "/share/{token}", Access::ShareLink}, &Impl::getSharePage},
        {{"GET", "/share/{token}/scene.glb", Access::ShareLink}, &Impl::getSceneGlb},
        {{"GET", "/share/{token}/scene.obj", Access::ShareLink}, &Impl::getSceneObj},
        {{"GET", "/share/{token}/scene.mtl", Access::ShareLink}, &Impl::getSceneMtl},
        {{"GET", "/share/{token}/measurements.json", Access::ShareLink}, &Impl::getSharedMeasurements},
        {{"GET", "/api/v1/operator/scans", Access::Operator}, &Impl::listScans},
        {{"DELETE", "/api/v1/operator/scans", Access::Operator}, &Impl::deleteAllScans},
        {{"POST", "/api/v1/operator/test-scan", Access::Operator}, &Impl::postTestScan},
        {{"GET", "/api/v1/operator/audit", Access::Operator}, &Impl::getAudit},
    };
    return table;
  }

  static std::string routePattern(const std::string& path) {
    std::string pattern = std::regex_replace(path, std::regex(R"(\{gid\})"), kGarmentIdPattern);
    pattern = std::regex_replace(pattern, std::regex(R"(\{(id|token)\})"), kIdPattern);
    return std::regex_replace(pattern, std::regex(R"(\.)"), R"(\.)");
  }

  void addRoutes() {
    std::map<std::string, std::set<std::string>> methodsOfPath;
    for (const Route& route : routes()) {
      methodsOfPath[route.info.path].insert(route.info.method);
      auto handler = [this, &route](const Request& req, Response& res) { dispatch(route, req, res); };
      const std::string pattern = routePattern(route.info.path);
      if (route.info.method == "GET") server.Get(pattern, handler);
      if (route.info.method == "POST") server.Post(pattern, handler);
      if (route.info.method == "PATCH") server.Patch(pattern, handler);
      if (route.info.method == "DELETE") server.Delete(pattern, handler);
    }
    // A known path with a method it does not take: 405, and the methods it does take.
    for (const auto& [path, methods] : methodsOfPath) {
      std::string allowed;
      for (const std::string& m : methods) allowed += (allowed.empty() ? "" : ", ") + m;
      auto refuse = [allowed](const Request& req, Response& res) {
        sendError(res, {405, "method_not_allowed", req.method + " is not allowed here (allowed: " + allowed + ")"});
        res.set_header("Allow", allowed);
      };
      const std::string pattern = routePattern(path);
      if (!methods.contains("GET")) server.Get(pattern, refuse);
      if (!methods.contains("POST")) server.Post(pattern, refuse);
      if (!methods.contains("PATCH")) server.Patch(pattern, refuse);
      if (!methods.contains("DELETE")) server.Delete(pattern, refuse);
      server.Put(pattern, refuse);
    }
  }

  void dispatch(const Route& route, const Request& req, Response& res) {
    Caller caller;
    if (req.matches.size() > 1) caller.scanId = req.matches[1];
    if (req.matches.size() > 2) caller.garmentId = req.matches[2];
    const auto started = std::chrono::steady_clock::now();
    if (auto denied = authorize(route.info.access, req, caller)) sendError(res, *denied);
    else (this->*route.handle)(req, res, caller);
    if (route.info.access == Access::ShareLink && res.status >= 400) asProblemPage(res);
    // What the daemon itself took, waiting for a garment being fitted included: the UI's latency
    // figures (and a browser's developer tools) tell it apart from the network and the page.
    char timing[48];
    std::snprintf(timing, sizeof timing, "handler;dur=%.1f",
                  std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count());
    res.set_header("Server-Timing", timing);
  }

  bool isOperator(std::string_view token) const {
    return !token.empty() && constantTimeEquals(token, options.operatorToken);
  }

  std::optional<HttpError> authorize(Access access, const Request& req, Caller& caller) const {
    caller.actor = "public";
    if (access == Access::Public) return std::nullopt;
    if (access == Access::ShareLink) return openShareLink(caller);
    const std::string header = req.get_header_value("Authorization");
    const std::string_view token = bearerToken(header);
    if (token.empty())
      return HttpError{401, "unauthorized", "this needs a token: Authorization: Bearer <token>"};
    if (isOperator(token)) {
      caller.actor = "operator";
      return std::nullopt;
    }
    auto scan = store.scanOfToken(tokenDigest(token));
    if (!scan) return httpError(scan.error());
    if (!*scan) return HttpError{401, "unauthorized", "the token is not valid (wrong, or its scan was deleted)"};
    if (access == Access::Operator)
      return HttpError{403, "forbidden", "this needs the operator's token; a customer's token does not open it"};
    if (**scan != caller.scanId) return HttpError{403, "forbidden", "this token is for another scan"};
    caller.actor = "customer";
    return std::nullopt;
  }

  // The path's {token} to the scan it opens, if it still does.
  std::optional<HttpError> openShareLink(Caller& caller) const {
    const auto link = shares.open(caller.scanId);
    auto scan = link ? store.findScan(link->scanId) : Result<std::optional<ScanRecord>>(std::nullopt);
    if (!scan) return httpError(scan.error());
    if (!*scan)
      return HttpError{404, "not_found", "This download link has ended. A link works for " + durationText(shares.lifetime()) +
                                             ", and ends when its scan is deleted or the station restarts."};
    caller.scanId = (*scan)->id;
    caller.actor = "share-link";
    caller.linkEndsAtMs = link->expiresAtMs;
    return std::nullopt;
  }

  // A phone opened the link: an error reads as a page, not as the API's JSON.
  static void asProblemPage(Response& res) {
    std::string message = "The station could not answer (" + std::to_string(res.status) + ").";
    try {
      message = nlohmann::json::parse(res.body).at("error").at("message").get<std::string>();
    } catch (const nlohmann::json::exception&) {
    }
    const char* title = res.status == 404 ? "This link has ended" : res.status == 409 ? "Your scan is not ready" : "Something went wrong";
    res.set_content(shareProblemPage(title, message), "text/html; charset=utf-8");
  }

  // The scan of the path, or the error that answers the request instead.
  std::optional<ScanRecord> findScan(const Caller& caller, Response& res) const {
    auto scan = store.findScan(caller.scanId);
    if (!scan) {
      sendError(res, httpError(scan.error()));
      return std::nullopt;
    }
    if (!*scan) sendError(res, {404, "not_found", "no scan " + caller.scanId});
    return *scan;
  }

  // A ready scan of the path; anything earlier has no complete file to give.
  std::optional<ScanRecord> findReadyScan(const Caller& caller, Response& res) const {
    auto scan = findScan(caller, res);
    if (!scan || scan->state == ScanState::Ready) return scan;
    sendError(res, {409, "not_ready", "scan " + scan->id + " is " + std::string(toString(scan->state)) +
                                          (scan->state == ScanState::Failed ? ": " + scan->failure : "")});
    return std::nullopt;
  }

  void sendScanFile(const Caller& caller, Response& res, const fs::path& relative, const char* contentType) {
    auto scan = findReadyScan(caller, res);
    if (!scan) return;
    auto bytes = readFile(store.scanFolder(scan->id) / relative);
    if (!bytes) return sendError(res, httpError(bytes.error()));
    res.set_content(std::move(*bytes), contentType);
  }

  void getStatus(const Request&, Response& res, const Caller&) {
    const StationSnapshot station = scans.snapshot();
    nlohmann::json heads = nlohmann::json::array();
    std::size_t connected = 0;
    for (const HeadInfo& head : station.heads) {
      heads.push_back({{"id", head.id}, {"serial", head.serial}, {"connected", head.connected}, {"status", head.status}});
      connected += head.connected;
    }
    sendJson(res, 200,
             {{"station", {{"state", station.current ? "busy" : "idle"}}},
              {"rig",
               {{"name", station.rigName},
                {"backend", station.rigBackend.starts_with("sim:") ? "simulated" : "hardware"},
                {"interlock_open", station.interlockOpen},
                {"heads_connected", connected},
                {"heads", heads},
                {"groups", station.schedule}}},
              {"store", {{"retention_seconds", station.retention.count()}}},
              {"downloads", {{"share", !options.shareHost.empty()}, {"link_seconds", shares.lifetime().count()}}},
              {"current_scan", station.current ? scanToJson(*station.current) : nlohmann::json(nullptr)},
              {"versions",
               {{"scanstation", SCANSTATION_VERSION}, {"api", "v1"}, {"recording_format", kRecordingVersion}}}});
  }

  void getEvents(const Request& req, Response& res, const Caller&) {
    // Resumes after the last event the client saw, if it says (a reconnecting EventSource does).
    std::uint64_t after = events.lastId();
    if (const std::string last = req.get_header_value("Last-Event-ID"); !last.empty()) {
      try {
        after = std::stoull(last);
      } catch (const std::exception&) {
        return sendError(res, {400, "bad_request", "Last-Event-ID: '" + last + "' is not an event id"});
      }
    }
    res.set_header("Cache-Control", "no-cache");
    auto lastSent = std::make_shared<std::uint64_t>(after);
    auto greeted = std::make_shared<bool>(false);
    res.set_chunked_content_provider("text/event-stream", [this, lastSent, greeted](std::size_t, httplib::DataSink& sink) {
      if (!*greeted) {
        // The stream is open from here: a client may wait for this before it acts.
        *greeted = true;
        const std::string hello = "retry: 2000\nevent: hello\ndata: " +
                                  nlohmann::json{{"last_id", *lastSent}}.dump() + "\n\n";
        return sink.write(hello.data(), hello.size());
      }
      const auto batch = events.waitAfter(*lastSent, kEventStreamPing);
      if (events.closed()) {
        sink.done();
        return true;
      }
      // A comment line when nothing happened: it finds clients that went away.
      if (batch.empty()) return sink.write(": ping\n\n", 8);
      for (const StationEvent& event : batch) {
        const std::string text = toServerSentEvent(event);
        if (!sink.write(text.data(), text.size())) return false;
        *lastSent = event.id;
      }
      return true;
    });
  }

  void postScan(const Request& req, Response& res, const Caller&) {
    const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object())
      return sendError(res, {400, "bad_request", "the body must be a JSON object: {\"consent\": true}"});
    if (!body.contains("consent") || body["consent"] != true)
      return sendError(res, {400, "consent_required",
                             "consent: must be true: the customer agrees to be scanned and to the data being kept "
                             "until deleted or expired"});
    startScan(res, ScanKind::Customer, "customer");
  }

  void postTestScan(const Request&, Response& res, const Caller&) { startScan(res, ScanKind::Test, "operator"); }

  void startScan(Response& res, ScanKind kind, const std::string& actor) {
    auto started = scans.start(kind, actor);
    if (!started) return sendError(res, httpError(started.error()));
    nlohmann::json body = {{"scan", scanToJson(started->scan)}};
    if (!started->token.empty()) body["token"] = started->token;
    res.set_header("Location", "/api/v1/scans/" + started->scan.id);
    sendJson(res, 202, body);
  }

  void getScan(const Request&, Response& res, const Caller& caller) {
    if (auto scan = findScan(caller, res)) sendJson(res, 200, scanToJson(*scan));
  }

  void deleteScan(const Request&, Response& res, const Caller& caller) {
    if (auto ok = scans.remove(caller.scanId, caller.actor); !ok) return sendError(res, httpError(ok.error()));
    garments.forget(caller.scanId);
    sendJson(res, 200, {{"id", caller.scanId}, {"state", "deleted"}});
  }

  void getMeasurements(const Request&, Response& res, const Caller& caller) {
    sendScanFile(caller, res, fs::path("body") / "measurements.json", "application/json");
  }

  void getBodyGlb(const Request&, Response& res, const Caller& caller) {
    sendScanFile(caller, res, "body.glb", "model/gltf-binary");
  }

  // The library; on a scan's body (?scan=ID, with that scan's token) or on an average figure.
  void getGarmentLibrary(const Request& req, Response& res, const Caller&) {
    std::optional<std::string> scanId;
    if (req.has_param("scan")) {
      Caller owner;
      owner.scanId = req.get_param_value("scan");
      if (auto denied = authorize(Access::ScanOwner, req, owner)) return sendError(res, *denied);
      scanId = owner.scanId;
    }
    auto library = garments.library(scanId);
    if (!library) return sendError(res, garmentError(library.error()));
    sendJson(res, 200, *library);
  }

  void listGarments(const Request&, Response& res, const Caller& caller) {
    auto rows = garments.list(caller.scanId);
    if (!rows) return sendError(res, garmentError(rows.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const GarmentRow& row : *rows) list.push_back(garmentToJson(row));
    sendJson(res, 200, {{"garments", list}});
  }

  void postGarment(const Request& req, Response& res, const Caller& caller) {
    auto request = garmentRequestFromJson(req.body, GarmentBody::New);
    if (!request) return sendError(res, httpError(request.error()));
    if (request->pattern.empty() && !request->sketch)
      return sendError(res, {400, "bad_request", "pattern or strokes: one is required (a garment from the library, GET /api/v1/garments, or a sketch)"});
    auto made = garments.create(caller.scanId, *request);
    if (!made) return sendError(res, garmentError(made.error()));
    res.set_header("Location", "/api/v1/scans/" + caller.scanId + "/garments/" + made->id);
    sendJson(res, 201, garmentToJson(*made));
  }

  void getGarment(const Request&, Response& res, const Caller& caller) {
    auto row = garments.find(caller.scanId, caller.garmentId);
    if (!row) return sendError(res, garmentError(row.error()));
    sendJson(res, 200, garmentToJson(*row));
  }

  void patchGarment(const Request& req, Response& res, const Caller& caller) {
    auto request = garmentRequestFromJson(req.body, GarmentBody::Change);
    if (!request) return sendError(res, httpError(request.error()));
    auto changed = garments.update(caller.scanId, caller.garmentId, *request);
    if (!changed) return sendError(res, garmentError(changed.error()));
    nlohmann::json refitted = nlohmann::json::array();
    for (std::size_t i = 1; i < changed->size(); ++i) refitted.push_back((*changed)[i].id);
    sendJson(res, 200, {{"garment", garmentToJson(changed->front())}, {"refitted", refitted}});
  }

  void deleteGarment(const Request&, Response& res, const Caller& caller) {
    if (auto ok = garments.remove(caller.scanId, caller.garmentId); !ok) return sendError(res, garmentError(ok.error()));
    sendJson(res, 200, {{"id", caller.garmentId}, {"state", "deleted"}});
  }

  void getGarmentGlb(const Request&, Response& res, const Caller& caller) {
    auto glb = garments.garmentGlb(caller.scanId, caller.garmentId);
    if (!glb) return sendError(res, garmentError(glb.error()));
    res.set_content(std::move(*glb), "model/gltf-binary");
  }

  // The scene's files as downloads under their own names, so that scene.obj's `mtllib scene.mtl`
  // finds the MTL beside it (the next endpoint) once both are saved.
  static void sendDownload(Response& res, std::string bytes, const char* contentType, const char* fileName) {
    res.set_header("Content-Disposition", std::string("attachment; filename=\"") + fileName + "\"");
    res.set_content(std::move(bytes), contentType);
  }

  void getSceneGlb(const Request&, Response& res, const Caller& caller) {
    auto glb = garments.sceneGlb(caller.scanId);
    if (!glb) return sendError(res, garmentError(glb.error()));
    sendDownload(res, std::move(*glb), "model/gltf-binary", "scene.glb");
  }

  void getSceneObj(const Request&, Response& res, const Caller& caller) {
    auto obj = garments.sceneObj(caller.scanId, "scene.mtl");
    if (!obj) return sendError(res, garmentError(obj.error()));
    sendDownload(res, std::move(obj->obj), "model/obj", "scene.obj");
  }

  void getSceneMtl(const Request&, Response& res, const Caller& caller) {
    auto obj = garments.sceneObj(caller.scanId, "scene.mtl");
    if (!obj) return sendError(res, garmentError(obj.error()));
    sendDownload(res, std::move(obj->mtl), "model/mtl", "scene.mtl");
  }

  // A download link for the customer's phone: the screen shows it as a QR code.
  void postShare(const Request&, Response& res, const Caller& caller) {
    if (options.shareHost.empty())
      return sendError(res, {409, "sharing_off", "download links are off on this station (downloads.share_host is not set)"});
    auto scan = findReadyScan(caller, res);
    if (!scan) return;
    const ShareLink link = shares.issue(scan->id);
    if (auto ok = store.audit({unixMillisecondsNow(), caller.actor, "share-link-created", scan->id,
                               "for " + std::to_string(shares.lifetime().count()) + " s"});
        !ok)
      return sendError(res, httpError(ok.error()));
    const std::string host = options.shareHost.find(':') == std::string::npos ? options.shareHost : "[" + options.shareHost + "]";
    sendJson(res, 201, {{"url", "http://" + host + ":" + std::to_string(port) + std::string(kSharePrefix) + link.token},
                        {"expires_at_ms", link.expiresAtMs},
                        {"link_seconds", shares.lifetime().count()}});
  }

  void getSharePage(const Request& req, Response& res, const Caller& caller) {
    if (!findReadyScan(caller, res)) return;
    const auto left = std::chrono::milliseconds(caller.linkEndsAtMs - unixMillisecondsNow());
    res.set_content(sharePage(req.path, std::chrono::duration_cast<std::chrono::seconds>(left)), "text/html; charset=utf-8");
  }

  void getSharedMeasurements(const Request& req, Response& res, const Caller& caller) {
    getMeasurements(req, res, caller);
    // Not an error (which sets its status; httplib makes the -1 of a plain answer its 200).
    if (res.status < 300) res.set_header("Content-Disposition", "attachment; filename=\"measurements.json\"");
  }

  void listScans(const Request&, Response& res, const Caller&) {
    auto all = store.listScans();
    if (!all) return sendError(res, httpError(all.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const ScanRecord& scan : *all) list.push_back(scanToJson(scan));
    sendJson(res, 200, {{"scans", list}});
  }

  void deleteAllScans(const Request&, Response& res, const Caller& caller) {
    auto removed = scans.removeAll(caller.actor);
    if (!removed) return sendError(res, httpError(removed.error()));
    garments.forgetAll();
    sendJson(res, 200, {{"deleted", *removed}});
  }

  void getAudit(const Request&, Response& res, const Caller&) {
    auto entries = store.auditLog();
    if (!entries) return sendError(res, httpError(entries.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const AuditEntry& e : *entries)
      list.push_back({{"at", rfc3339(e.atMs)}, {"actor", e.actor}, {"action", e.action}, {"scan", e.scanId},
                      {"detail", e.detail}});
    sendJson(res, 200, {{"entries", list}});
  }
};

const std::vector<EndpointInfo>& apiEndpoints() {
  static const std::vector<EndpointInfo> endpoints = [] {
    std::vector<EndpointInfo> infos;
    for (const auto& route : HttpApi::Impl::routes()) infos.push_back(route.info);
    return infos;
  }();
  return endpoints;
}

HttpApi::HttpApi(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

HttpApi::~HttpApi() { stop(); }

Result<std::unique_ptr<HttpApi>> HttpApi::bind(const HttpOptions& options, ScanService& scans, GarmentService& garments,
                                               Store& store, EventBus& events) {
  auto impl = std::make_unique<Impl>(options, scans, garments, store, events);
  StationServer& server = impl->server;
  server.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
  server.set_payload_max_length(options.maxRequestBytes);
  // The API starts scans and deletes them: from the network (a station listening beyond itself for
  // its download links), only those links answer, unless the config opens the rest too.
  if (!options.apiFromNetwork)
    server.set_pre_routing_handler([](const Request& req, Response& res) {
      if (isLoopback(req.remote_addr) || req.path.starts_with(kSharePrefix)) return httplib::Server::HandlerResponse::Unhandled;
      sendError(res, {403, "forbidden", "from the network this station answers only download links (/share/...); "
                                        "its API and screens are the station's own (server.api_from_network)"});
      return httplib::Server::HandlerResponse::Handled;
    });
  server.set_keep_alive_timeout(2);  // idle connections hold a thread, and a stop waits for them
  server.set_keep_alive_max_count(1000);  // a poller keeps its connection, not a reconnect every 5 requests
  server.set_read_timeout(5);
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;  // already the API's own error
    sendError(res, statusError(res.status, req));
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler([](const Request& req, Response& res, std::exception_ptr error) {
    std::string what = "unknown exception";
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    logger("http")->error("{} {}: {}", req.method, loggablePath(req.path), what);
    sendError(res, {500, "internal", "the request failed inside the daemon: " + what});
  });
  server.set_logger([](const Request& req, const Response& res) {
    logger("http")->debug("{} {} -> {} ({})", req.method, loggablePath(req.path), res.status, res.get_header_value("Server-Timing"));
  });
  impl->addRoutes();
  std::error_code ec;
  if (!fs::is_directory(options.uiFolder, ec) || !server.set_mount_point("/", options.uiFolder.string()))
    return fail(ErrorCode::NotFound, "server.ui: " + options.uiFolder.string() + ": not a folder");
  // httplib brotli-compresses text/* and application/javascript, at quality 11 and afresh on every
  // request, whenever the browser accepts br: 5 s for three.js's 1.4 MB, a kiosk waiting on a
  // blank page. application/x-javascript is a JavaScript type that browsers run as a module and
  // httplib sends as it is, which on loopback takes milliseconds.
  for (const char* extension : {"js", "mjs"}) server.set_file_extension_and_mimetype_mapping(extension, "application/x-javascript");

  const auto& [host, port] = options.listen;
  const std::string address = host + ":" + std::to_string(port);
  if (port == 0) {
    impl->port = server.bind_to_any_port(host);
    if (impl->port <= 0) return fail(ErrorCode::Io, "cannot listen on " + host + " (any port)");
  } else {
    if (!server.bind_to_port(host, port))
      return fail(ErrorCode::Io, "cannot listen on " + address + " (in use, or not an address of this machine?)");
    impl->port = port;
  }
  server.widenBacklog();
  return std::unique_ptr<HttpApi>(new HttpApi(std::move(impl)));
}

int HttpApi::port() const { return impl_->port; }

void HttpApi::start() {
  impl_->listener = std::thread([impl = impl_.get()] { impl->server.listen_after_bind(); });
}

void HttpApi::stop() {
  if (!impl_) return;
  impl_->server.stop();
  if (impl_->listener.joinable()) impl_->listener.join();
}

}  // namespace scanstation::server
