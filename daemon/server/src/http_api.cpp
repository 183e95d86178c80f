#include "scanstation/server/http_api.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <variant>

#include "scanstation/common/files.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/server/access.hpp"
#include "scanstation/server/api_requests.hpp"
#include "scanstation/server/route_path.hpp"
#include "scanstation/server/share_links.hpp"
#include "scanstation/server/share_page.hpp"
#include "scanstation/server/static_files.hpp"
#include "scanstation/server/web_security.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;

constexpr auto kEventStreamPing = std::chrono::seconds(1);
// Where download links live: outside the API, as what a phone opens (the table's /share/ routes).
constexpr std::string_view kSharePrefix = "/share/";

// The kiosk's listener: the station's browser, its viewers and tools, each connection on a thread
// of its own (a garment fit or an event stream may hold one for long).
constexpr unsigned kKioskConnections = 128;
constexpr unsigned kKioskIdleSeconds = 30;
constexpr std::size_t kKioskConnectionMemory = 64 * 1024;
// The download links' listener: phones on the shop's network, served from a small epoll pool, a few
// connections per address, a short idle timeout; a slow or hostile client costs a slot, not a thread.
constexpr unsigned kDownloadsConnections = 64;
constexpr unsigned kDownloadsPerAddress = 4;
constexpr unsigned kDownloadsThreads = 2;
constexpr unsigned kDownloadsIdleSeconds = 10;
constexpr std::size_t kDownloadsConnectionMemory = 16 * 1024;

enum class Listener { Kiosk, Downloads };

// JSON as sent: text the daemon did not write (a USB serial, a file name) may hold bytes that are
// not UTF-8, which become U+FFFD instead of an exception.
std::string jsonText(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

HttpResponse jsonResponse(int status, const nlohmann::json& body) {
  HttpResponse response;
  response.status = status;
  response.setContent(jsonText(body), "application/json");
  return response;
}

HttpResponse errorResponse(const HttpError& error) {
  HttpResponse response = jsonResponse(error.status, {{"error", {{"code", error.code}, {"message", error.message}}}});
  if (error.status == 401) response.setHeader("WWW-Authenticate", "Bearer");
  return response;
}

// An error of the daemon's own: the request's fault as 4xx with its message; anything else a 500
// that says no more than that (its message may name the data folder's paths), logged in full.
HttpError httpError(const Error& error) {
  switch (error.code) {
    case ErrorCode::NotFound:
      return {404, "not_found", error.message};
    case ErrorCode::InvalidState:
      return {409, "conflict", error.message};
    case ErrorCode::InvalidInput:
      return {400, "bad_request", error.message};
    default:
      logger("http")->error("{}", error.message);
      return {500, "internal", "the request failed inside the daemon; the station's log has the details"};
  }
}

// A garment request the library refuses (an unknown pattern or parameter, a value out of range,
// a stroke that misses the body, a change of the other kind of garment's: moves of a pattern
// garment, params of a sketched one) is well-formed but cannot be made: 422, with what was wrong.
HttpError garmentError(const Error& error) {
  if (error.code == ErrorCode::InvalidInput) return {422, "invalid_garment", error.message};
  return httpError(error);
}

std::string timing(std::chrono::steady_clock::time_point started) {
  char text[48];
  std::snprintf(text, sizeof text, "handler;dur=%.1f",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count());
  return text;
}

// Who is calling, once the route's access check passed.
struct Caller {
  std::string actor;              // "public", "customer", "operator", "share-link"
  std::string scanId;             // the {id} of the path, when it has one (the scan of a {token})
  std::string garmentId;          // the {gid} of the path, when it has one
  std::int64_t linkEndsAtMs = 0;  // a share link's, Unix time
};

}  // namespace

struct HttpApi::Impl {
  using Handler = HttpResponse (Impl::*)(const HttpRequest&, const Caller&);
  struct Route {
    EndpointInfo info;
    Handler handle;
  };

  HttpOptions options;
  ScanService& scans;
  GarmentService& garments;
  Store& store;
  EventBus& events;
  ShareLinks shares;
  StaticFiles ui;
  FailedAttempts wrongTokens;
  std::vector<std::string> downloadsAuthorities;  // the Host a link's URL names; none: any
  std::unique_ptr<HttpServer> kiosk;
  std::unique_ptr<HttpServer> downloads;
  int kioskPort = 0;

  Impl(HttpOptions o, ScanService& s, GarmentService& g, Store& st, EventBus& e, StaticFiles files)
      : options(std::move(o)),
        scans(s),
        garments(g),
        store(st),
        events(e),
        shares(options.downloads.linkLifetime, options.downloads.linksPerScan, unixMillisecondsNow),
        ui(std::move(files)),
        wrongTokens(unixMillisecondsNow) {
    // With TLS of its own the listener is on the network, where a page of another name may point
    // at it (DNS rebinding); behind a reverse proxy it is on loopback, and the proxy names the host.
    if (options.downloads.enabled() && options.tls) {
      std::string authority = options.downloads.publicUrl.substr(std::string_view("https://").size());
      std::ranges::transform(authority, authority.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      downloadsAuthorities.push_back(authority);
      if (!authority.ends_with(":443") && authority.find(':') == std::string::npos)
        downloadsAuthorities.push_back(authority + ":443");
    }
  }

  // The one table of the API: every endpoint, who may call it, what answers it.
  static const std::vector<Route>& routes() {
    static const std::vector<Route> table = {
        {{"GET", "/api/v1/status", Access::Public}, &Impl::getStatus},
        {{"GET", "/api/v1/events", Access::Public}, &Impl::getStationEvents},
        {{"POST", "/api/v1/scans", Access::Public}, &Impl::postScan},
        {{"GET", "/api/v1/scans/{id}", Access::ScanOwner}, &Impl::getScan},
        {{"DELETE", "/api/v1/scans/{id}", Access::ScanOwner}, &Impl::deleteScan},
        {{"GET", "/api/v1/scans/{id}/events", Access::ScanOwner}, &Impl::getScanEvents},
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
        {{"DELETE", "/api/v1/scans/{id}/share", Access::ScanOwner}, &Impl::deleteShares},
        {{"GET", "/share/{token}", Access::ShareLink}, &Impl::getSharePage},
        {{"GET", "/share/{token}/scene.glb", Access::ShareLink}, &Impl::getSceneGlb},
        {{"GET", "/share/{token}/scene.obj", Access::ShareLink}, &Impl::getSceneObj},
        {{"GET", "/share/{token}/scene.mtl", Access::ShareLink}, &Impl::getSceneMtl},
        {{"GET", "/share/{token}/measurements.json", Access::ShareLink}, &Impl::getSharedMeasurements},
        {{"GET", "/api/v1/operator/scans", Access::Operator}, &Impl::listScans},
        {{"DELETE", "/api/v1/operator/scans", Access::Operator}, &Impl::deleteAllScans},
        {{"POST", "/api/v1/operator/test-scan", Access::Operator}, &Impl::postTestScan},
        {{"GET", "/api/v1/operator/audit", Access::Operator}, &Impl::getAudit},
        {{"GET", "/api/v1/operator/events", Access::Operator}, &Impl::getAllEvents},
    };
    return table;
  }

  static Listener listenerOf(const Route& route) {
    return route.info.access == Access::ShareLink ? Listener::Downloads : Listener::Kiosk;
  }

  HttpResponse serve(Listener listener, const HttpRequest& request) {
    const auto started = std::chrono::steady_clock::now();
    HttpResponse response = answer(listener, request);
    addSecurityHeaders(response, request.overTls);
    // What the daemon itself took, waiting for a garment being fitted included: the UI's latency
    // figures (and a browser's developer tools) tell it apart from the network and the page.
    response.setHeader("Server-Timing", timing(started));
    return response;
  }

  HttpResponse answer(Listener listener, const HttpRequest& request) {
    const auto refused = listener == Listener::Kiosk ? checkKioskRequest(request, kioskPort)
                                                     : checkDownloadsRequest(request, downloadsAuthorities);
    if (refused) return listener == Listener::Kiosk ? errorResponse(*refused) : asProblemPage(errorResponse(*refused));
    const std::string method = request.method == "HEAD" ? "GET" : request.method;
    std::string allowed;
    std::vector<std::string> captures;
    for (const Route& route : routes()) {
      if (listenerOf(route) != listener || !matchRoutePath(route.info.path, request.path, captures)) continue;
      if (route.info.method != method) {
        allowed += (allowed.empty() ? "" : ", ") + route.info.method;
        continue;
      }
      return call(route, request, captures);
    }
    // A known path with a method it does not take: 405, and the methods it does take.
    if (!allowed.empty()) {
      HttpResponse response =
          errorResponse({405, "method_not_allowed", "this method is not allowed here (allowed: " + allowed + ")"});
      response.setHeader("Allow", allowed);
      return response;
    }
    if (listener == Listener::Downloads)
      return asProblemPage(errorResponse({404, "not_found", "There is no such download link."}));
    if (request.path.starts_with("/api/"))
      return errorResponse({404, "not_found", "no such endpoint (the API: docs/api/openapi.json)"});
    if (method != "GET") {
      HttpResponse response = errorResponse({405, "method_not_allowed", "the UI's files take GET only"});
      response.setHeader("Allow", "GET");
      return response;
    }
    if (auto file = ui.open(request.path)) return std::move(*file);
    return errorResponse({404, "not_found", "no such page or file"});
  }

  HttpResponse call(const Route& route, const HttpRequest& request, const std::vector<std::string>& captures) {
    Caller caller;
    if (!captures.empty()) caller.scanId = captures[0];
    if (captures.size() > 1) caller.garmentId = captures[1];
    if (auto denied = authorize(route.info.access, request, caller)) {
      HttpResponse response = errorResponse(*denied);
      return route.info.access == Access::ShareLink ? asProblemPage(std::move(response)) : response;
    }
    HttpResponse response = (this->*route.handle)(request, caller);
    if (route.info.access == Access::ShareLink && response.status >= 400) return asProblemPage(std::move(response));
    if (response.status < 400) auditRead(route, caller);
    return response;
  }

  // Staff reading a customer's scan, and a phone taking a file by a link: each in the audit log.
  void auditRead(const Route& route, const Caller& caller) {
    std::string action;
    if (caller.actor == "operator" && route.info.method == "GET" && route.info.access == Access::ScanOwner)
      action = "staff-read";
    if (caller.actor == "operator" && route.info.path == "/api/v1/operator/scans" && route.info.method == "GET")
      action = "staff-read";
    if (caller.actor == "share-link" && route.info.path != "/share/{token}") action = "share-download";
    if (action.empty() || route.info.path.ends_with("/events")) return;
    const std::string detail = route.info.path.substr(route.info.path.rfind('/') + 1);
    if (auto ok = store.audit({unixMillisecondsNow(), caller.actor, action, caller.scanId, detail}); !ok)
      logger("http")->error("audit: {}", ok.error().message);
  }

  bool isOperator(std::string_view token) const {
    return !token.empty() && constantTimeEquals(token, options.operatorToken);
  }

  std::optional<HttpError> authorize(Access access, const HttpRequest& req, Caller& caller) {
    caller.actor = "public";
    if (access == Access::Public) return std::nullopt;
    if (access == Access::ShareLink) return openShareLink(caller);
    const std::string_view token = bearerToken(req.header("authorization"));
    if (token.empty()) return HttpError{401, "unauthorized", "this needs a token: Authorization: Bearer <token>"};
    // Guessing is slowed for every token at once: a customer's is as good as a scan's data.
    if (const auto wait = wrongTokens.lockedFor(); wait.count() > 0)
      return HttpError{429, "too_many_attempts",
                       "too many wrong tokens: try again in " + std::to_string(wait.count()) + " s"};
    if (isOperator(token)) {
      caller.actor = "operator";
      return std::nullopt;
    }
    auto scan = store.scanOfToken(tokenDigest(token));
    if (!scan) return httpError(scan.error());
    if (!*scan) {
      const bool nowLocked = wrongTokens.record();
      // No scan id: the path's is the caller's word, and a deleted scan's id must not come back.
      if (auto ok = store.audit({unixMillisecondsNow(), "public", nowLocked ? "tokens-locked" : "token-refused", "",
                                 access == Access::Operator ? "operator endpoint" : "scan endpoint"});
          !ok)
        logger("http")->error("audit: {}", ok.error().message);
      return HttpError{401, "unauthorized", "the token is not valid (wrong, or its scan was deleted)"};
    }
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
      return HttpError{
          404, "not_found",
          "This download link has ended. A link works for " + durationText(shares.lifetime()) +
              ", and ends when the customer finishes, when the scan is deleted, or when the station restarts."};
    caller.scanId = (*scan)->id;
    caller.actor = "share-link";
    caller.linkEndsAtMs = link->expiresAtMs;
    return std::nullopt;
  }

  // A phone opened the link: an error reads as a page, not as the API's JSON.
  static HttpResponse asProblemPage(HttpResponse response) {
    std::string message = "The station could not answer (" + std::to_string(response.status) + ").";
    const nlohmann::json error = nlohmann::json::parse(response.body, nullptr, false);
    if (error.is_object() && error.contains("error") && error["error"].value("message", nlohmann::json()).is_string())
      message = error["error"]["message"].get<std::string>();
    const char* title = response.status == 404   ? "This link has ended"
                        : response.status == 409 ? "Your scan is not ready"
                                                 : "Something went wrong";
    const SharePageText page = shareProblemPage(title, message);
    response.setContent(page.html, "text/html; charset=utf-8");
    response.setHeader("Content-Security-Policy", page.contentSecurityPolicy);
    return response;
  }

  // The scan of the path, or the error that answers the request instead.
  Result<ScanRecord> findScan(const Caller& caller) const {
    auto scan = store.findScan(caller.scanId);
    if (!scan) return fail(scan.error());
    if (!*scan) return fail(ErrorCode::NotFound, "no scan " + caller.scanId);
    return **scan;
  }

  // A ready scan of the path; anything earlier has no complete file to give.
  std::variant<ScanRecord, HttpResponse> findReadyScan(const Caller& caller) const {
    auto scan = findScan(caller);
    if (!scan) return errorResponse(httpError(scan.error()));
    if (scan->state == ScanState::Ready) return *scan;
    return errorResponse({409, "not_ready",
                          "scan " + scan->id + " is " + std::string(toString(scan->state)) +
                              (scan->state == ScanState::Failed ? ": " + scan->failure : "")});
  }

  HttpResponse sendScanFile(const Caller& caller, const fs::path& relative, const char* contentType) {
    auto scan = findReadyScan(caller);
    if (auto* refused = std::get_if<HttpResponse>(&scan)) return std::move(*refused);
    auto bytes = store.readScanFile(std::get<ScanRecord>(scan).id, relative);
    // A ready scan's file that cannot be read is the station's fault, whatever the reason.
    if (!bytes) return errorResponse(httpError(Error{ErrorCode::Io, bytes.error().message}));
    HttpResponse response;
    response.setContent(std::move(*bytes), contentType);
    return response;
  }

  HttpResponse getStatus(const HttpRequest&, const Caller&) {
    const StationSnapshot station = scans.snapshot();
    nlohmann::json heads = nlohmann::json::array();
    std::size_t connected = 0;
    for (const HeadInfo& head : station.heads) {
      heads.push_back(
          {{"id", head.id}, {"serial", head.serial}, {"connected", head.connected}, {"status", head.status}});
      connected += head.connected;
    }
    return jsonResponse(
        200,
        {{"station", {{"state", station.current ? "busy" : "idle"}}},
         {"rig",
          {{"name", station.rigName},
           {"backend", station.rigBackend.starts_with("sim:") ? "simulated" : "hardware"},
           {"interlock_open", station.interlockOpen},
           {"heads_connected", connected},
           {"heads", heads},
           {"groups", station.schedule}}},
         {"store", {{"retention_seconds", station.retention.count()}}},
         {"downloads", {{"share", options.downloads.enabled()}, {"link_seconds", shares.lifetime().count()}}},
         {"current_scan", station.current ? scanToJson(*station.current) : nlohmann::json(nullptr)},
         {"versions", {{"scanstation", SCANSTATION_VERSION}, {"api", "v1"}, {"recording_format", kRecordingVersion}}}});
  }

  // Server-Sent Events of the bus that `belongs` passes, resuming after the client's Last-Event-ID;
  // the stream ends after an event that `ends` says is the last of it.
  HttpResponse streamEvents(const HttpRequest& req, std::function<bool(const StationEvent&)> belongs,
                            std::function<bool(const StationEvent&)> ends) {
    std::uint64_t after = events.lastId();
    if (const std::string& last = req.header("last-event-id"); !last.empty()) {
      const auto [end, ec] = std::from_chars(last.data(), last.data() + last.size(), after);
      if (ec != std::errc() || end != last.data() + last.size())
        return errorResponse({400, "bad_request", "Last-Event-ID: not an event id (a whole number)"});
      // An id this daemon never sent is one from before a restart: everything it holds is new to the client.
      if (after > events.lastId()) after = 0;
    }
    struct State {
      std::uint64_t lastSent;
      bool greeted = false, done = false;
    };
    auto state = std::make_shared<State>(State{after});
    HttpResponse response;
    response.setHeader("Content-Type", "text/event-stream");
    response.setHeader("Cache-Control", "no-store");
    response.stream = [this, state, belongs = std::move(belongs),
                       ends = std::move(ends)]() -> std::optional<std::string> {
      if (!state->greeted) {
        // The stream is open from here: a client may wait for this before it acts.
        state->greeted = true;
        return "retry: 2000\nevent: hello\ndata: " + jsonText({{"last_id", state->lastSent}}) + "\n\n";
      }
      if (state->done || events.closed()) return std::nullopt;
      const auto batch = events.waitAfter(state->lastSent, kEventStreamPing);
      if (events.closed()) return std::nullopt;
      std::string text;
      for (const StationEvent& event : batch) {
        state->lastSent = event.id;
        if (!belongs(event)) continue;
        text += toServerSentEvent(event);
        if (ends(event)) {
          state->done = true;
          break;
        }
      }
      // A comment line when nothing of this stream's happened: it finds clients that went away.
      return text.empty() ? std::string(": ping\n\n") : text;
    };
    return response;
  }

  // The station's own events only (the rig, busy or idle): the kiosk's screen before a scan is its.
  HttpResponse getStationEvents(const HttpRequest& req, const Caller&) {
    return streamEvents(
        req, [](const StationEvent& e) { return e.scanId.empty(); }, [](const StationEvent&) { return false; });
  }

  // One scan's events, for its customer's screen; it ends with the scan's deletion.
  HttpResponse getScanEvents(const HttpRequest& req, const Caller& caller) {
    const std::string id = caller.scanId;
    return streamEvents(
        req, [id](const StationEvent& e) { return e.scanId == id; },
        [](const StationEvent& e) { return e.type == "scan" && e.data.value("state", "") == "deleted"; });
  }

  // Everything, for the staff's screen.
  HttpResponse getAllEvents(const HttpRequest& req, const Caller&) {
    return streamEvents(
        req, [](const StationEvent&) { return true; }, [](const StationEvent&) { return false; });
  }

  HttpResponse postScan(const HttpRequest& req, const Caller&) {
    auto body = scanStartFromJson(req.body);
    if (!body) return errorResponse(httpError(body.error()));
    if (!body->consent)
      return errorResponse({400, "consent_required",
                            "consent: must be true: the customer agrees to be scanned and to the data being kept "
                            "until deleted or expired"});
    // What the customer agreed to: the text of that version, and the retention the screen showed.
    ScanRequest request;
    request.consent = {body->consentVersion, scans.snapshot().retention.count(), unixMillisecondsNow(),
                       body->fieldRecording};
    return startScan(request, "customer");
  }

  HttpResponse postTestScan(const HttpRequest& req, const Caller&) {
    auto body = testScanFromJson(req.body);
    if (!body) return errorResponse(httpError(body.error()));
    ScanRequest request;
    request.kind = ScanKind::Test;
    request.keepFrames = body->keepFrames;
    return startScan(request, "operator");
  }

  HttpResponse startScan(const ScanRequest& request, const std::string& actor) {
    auto started = scans.start(request, actor);
    if (!started) return errorResponse(httpError(started.error()));
    nlohmann::json body = {{"scan", scanToJson(started->scan)}};
    if (!started->token.empty()) body["token"] = started->token;
    HttpResponse response = jsonResponse(202, body);
    response.setHeader("Location", "/api/v1/scans/" + started->scan.id);
    return response;
  }

  HttpResponse getScan(const HttpRequest&, const Caller& caller) {
    auto scan = findScan(caller);
    if (!scan) return errorResponse(httpError(scan.error()));
    return jsonResponse(200, scanToJson(*scan));
  }

  HttpResponse deleteScan(const HttpRequest&, const Caller& caller) {
    if (auto ok = scans.remove(caller.scanId, caller.actor); !ok) return errorResponse(httpError(ok.error()));
    shares.revoke(caller.scanId);
    return jsonResponse(200, {{"id", caller.scanId}, {"state", "deleted"}});
  }

  HttpResponse getMeasurements(const HttpRequest&, const Caller& caller) {
    return sendScanFile(caller, fs::path("body") / "measurements.json", "application/json");
  }

  HttpResponse getBodyGlb(const HttpRequest&, const Caller& caller) {
    return sendScanFile(caller, "body.glb", "model/gltf-binary");
  }

  // The library; on a scan's body (?scan=ID, with that scan's token) or on an average figure.
  HttpResponse getGarmentLibrary(const HttpRequest& req, const Caller&) {
    std::optional<std::string> scanId;
    if (const auto scan = req.query.find("scan"); scan != req.query.end()) {
      Caller owner;
      owner.scanId = scan->second;
      if (auto denied = authorize(Access::ScanOwner, req, owner)) return errorResponse(*denied);
      scanId = owner.scanId;
    }
    auto library = garments.library(scanId);
    if (!library) return errorResponse(garmentError(library.error()));
    return jsonResponse(200, *library);
  }

  HttpResponse listGarments(const HttpRequest&, const Caller& caller) {
    auto rows = garments.list(caller.scanId);
    if (!rows) return errorResponse(garmentError(rows.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const GarmentRow& row : *rows) list.push_back(garmentToJson(row));
    return jsonResponse(200, {{"garments", list}});
  }

  HttpResponse postGarment(const HttpRequest& req, const Caller& caller) {
    auto request = garmentRequestFromJson(req.body, GarmentBody::New);
    if (!request) return errorResponse(httpError(request.error()));
    if (request->pattern.empty() && !request->sketch)
      return errorResponse(
          {400, "bad_request",
           "pattern or strokes: one is required (a garment from the library, GET /api/v1/garments, or a sketch)"});
    auto made = garments.create(caller.scanId, *request);
    if (!made) return errorResponse(garmentError(made.error()));
    HttpResponse response = jsonResponse(201, garmentToJson(*made));
    response.setHeader("Location", "/api/v1/scans/" + caller.scanId + "/garments/" + made->id);
    return response;
  }

  HttpResponse getGarment(const HttpRequest&, const Caller& caller) {
    auto row = garments.find(caller.scanId, caller.garmentId);
    if (!row) return errorResponse(garmentError(row.error()));
    return jsonResponse(200, garmentToJson(*row));
  }

  HttpResponse patchGarment(const HttpRequest& req, const Caller& caller) {
    auto request = garmentRequestFromJson(req.body, GarmentBody::Change);
    if (!request) return errorResponse(httpError(request.error()));
    auto changed = garments.update(caller.scanId, caller.garmentId, *request);
    if (!changed) return errorResponse(garmentError(changed.error()));
    nlohmann::json refitted = nlohmann::json::array();
    for (std::size_t i = 1; i < changed->size(); ++i) refitted.push_back((*changed)[i].id);
    return jsonResponse(200, {{"garment", garmentToJson(changed->front())}, {"refitted", refitted}});
  }

  HttpResponse deleteGarment(const HttpRequest&, const Caller& caller) {
    if (auto ok = garments.remove(caller.scanId, caller.garmentId); !ok) return errorResponse(garmentError(ok.error()));
    return jsonResponse(200, {{"id", caller.garmentId}, {"state", "deleted"}});
  }

  HttpResponse getGarmentGlb(const HttpRequest&, const Caller& caller) {
    auto glb = garments.garmentGlb(caller.scanId, caller.garmentId);
    if (!glb) return errorResponse(garmentError(glb.error()));
    HttpResponse response;
    response.setContent(std::move(*glb), "model/gltf-binary");
    return response;
  }

  // The scene's files as downloads under their own names, so that scene.obj's `mtllib scene.mtl`
  // finds the MTL beside it (the next endpoint) once both are saved.
  static HttpResponse download(std::string bytes, const char* contentType, const char* fileName) {
    HttpResponse response;
    response.setContent(std::move(bytes), contentType);
    response.setHeader("Content-Disposition", std::string("attachment; filename=\"") + fileName + "\"");
    return response;
  }

  HttpResponse getSceneGlb(const HttpRequest&, const Caller& caller) {
    auto glb = garments.sceneGlb(caller.scanId);
    if (!glb) return errorResponse(garmentError(glb.error()));
    return download(std::move(*glb), "model/gltf-binary", "scene.glb");
  }

  HttpResponse getSceneObj(const HttpRequest&, const Caller& caller) {
    auto obj = garments.sceneObj(caller.scanId, "scene.mtl");
    if (!obj) return errorResponse(garmentError(obj.error()));
    return download(std::move(obj->obj), "model/obj", "scene.obj");
  }

  HttpResponse getSceneMtl(const HttpRequest&, const Caller& caller) {
    auto obj = garments.sceneObj(caller.scanId, "scene.mtl");
    if (!obj) return errorResponse(garmentError(obj.error()));
    return download(std::move(obj->mtl), "model/mtl", "scene.mtl");
  }

  // A download link for the customer's phone: the screen shows it as a QR code.
  HttpResponse postShare(const HttpRequest&, const Caller& caller) {
    if (!options.downloads.enabled())
      return errorResponse({409, "sharing_off",
                            "download links are off on this station ([downloads] listen and public_url are not set)"});
    auto scan = findReadyScan(caller);
    if (auto* refused = std::get_if<HttpResponse>(&scan)) return std::move(*refused);
    const ShareLink link = shares.issue(caller.scanId);
    if (auto ok = store.audit({unixMillisecondsNow(), caller.actor, "share-link-created", caller.scanId,
                               "for " + std::to_string(shares.lifetime().count()) + " s"});
        !ok)
      return errorResponse(httpError(ok.error()));
    return jsonResponse(201, {{"url", options.downloads.publicUrl + std::string(kSharePrefix) + link.token},
                              {"expires_at_ms", link.expiresAtMs},
                              {"link_seconds", shares.lifetime().count()}});
  }

  // The customer finished: every link of the scan ends now, not when its time runs out.
  HttpResponse deleteShares(const HttpRequest&, const Caller& caller) {
    const std::size_t revoked = shares.revoke(caller.scanId);
    if (revoked > 0)
      if (auto ok = store.audit(
              {unixMillisecondsNow(), caller.actor, "share-links-revoked", caller.scanId, std::to_string(revoked)});
          !ok)
        logger("http")->error("audit: {}", ok.error().message);
    return jsonResponse(200, {{"revoked", revoked}});
  }

  HttpResponse getSharePage(const HttpRequest& req, const Caller& caller) {
    auto scan = findReadyScan(caller);
    if (auto* refused = std::get_if<HttpResponse>(&scan)) return std::move(*refused);
    const auto left = std::chrono::milliseconds(caller.linkEndsAtMs - unixMillisecondsNow());
    const SharePageText page = sharePage(req.path, std::chrono::duration_cast<std::chrono::seconds>(left));
    HttpResponse response;
    response.setContent(page.html, "text/html; charset=utf-8");
    response.setHeader("Content-Security-Policy", page.contentSecurityPolicy);
    return response;
  }

  HttpResponse getSharedMeasurements(const HttpRequest& req, const Caller& caller) {
    HttpResponse response = getMeasurements(req, caller);
    if (response.status < 300) response.setHeader("Content-Disposition", "attachment; filename=\"measurements.json\"");
    return response;
  }

  HttpResponse listScans(const HttpRequest&, const Caller&) {
    auto all = store.listScans();
    if (!all) return errorResponse(httpError(all.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const ScanRecord& scan : *all) list.push_back(scanToJson(scan));
    return jsonResponse(200, {{"scans", list}});
  }

  HttpResponse deleteAllScans(const HttpRequest&, const Caller& caller) {
    auto removed = scans.removeAll(caller.actor);
    if (!removed) return errorResponse(httpError(removed.error()));
    return jsonResponse(200, {{"deleted", removed->removed}, {"failed", removed->failed}});
  }

  HttpResponse getAudit(const HttpRequest&, const Caller&) {
    auto entries = store.auditLog();
    if (!entries) return errorResponse(httpError(entries.error()));
    nlohmann::json list = nlohmann::json::array();
    for (const AuditEntry& e : *entries)
      list.push_back({{"at", rfc3339(e.atMs)},
                      {"actor", e.actor},
                      {"action", e.action},
                      {"scan", e.scanId},
                      {"detail", e.detail}});
    return jsonResponse(200, {{"entries", list}});
  }

  // What the listeners refuse on their own, in the API's error form (a page on the links' listener).
  HttpRefusal refusal(Listener listener) {
    return [listener](int status, const std::string& code, const std::string& message) {
      HttpResponse response = errorResponse({status, code, message});
      if (listener == Listener::Downloads) response = asProblemPage(std::move(response));
      addSecurityHeaders(response, false);
      return response;
    };
  }

  Status listen() {
    ListenerOptions kioskOptions;
    kioskOptions.name = "kiosk";
    kioskOptions.address = options.listen;
    kioskOptions.threads = ListenerOptions::Threads::PerConnection;
    kioskOptions.maxConnections = kKioskConnections;
    kioskOptions.idleTimeoutSeconds = kKioskIdleSeconds;
    kioskOptions.connectionMemoryBytes = kKioskConnectionMemory;
    kioskOptions.maxBodyBytes = options.maxRequestBytes;
    auto started = HttpServer::start(
        kioskOptions, [this](const HttpRequest& r) { return serve(Listener::Kiosk, r); }, refusal(Listener::Kiosk));
    if (!started) return fail(started.error().context("server.listen"));
    kiosk = std::move(*started);
    kioskPort = kiosk->port();
    if (!options.downloads.enabled()) return {};

    ListenerOptions linkOptions;
    linkOptions.name = "downloads";
    linkOptions.address = *options.downloads.listen;
    linkOptions.threads = ListenerOptions::Threads::Pool;
    linkOptions.poolThreads = kDownloadsThreads;
    linkOptions.maxConnections = kDownloadsConnections;
    linkOptions.maxConnectionsPerAddress = kDownloadsPerAddress;
    linkOptions.idleTimeoutSeconds = kDownloadsIdleSeconds;
    linkOptions.connectionMemoryBytes = kDownloadsConnectionMemory;
    linkOptions.acceptsBodies = false;
    linkOptions.tls = options.tls;
    auto links = HttpServer::start(
        linkOptions, [this](const HttpRequest& r) { return serve(Listener::Downloads, r); },
        refusal(Listener::Downloads));
    if (!links) return fail(links.error().context("downloads.listen"));
    downloads = std::move(*links);
    return {};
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

Result<std::unique_ptr<HttpApi>> HttpApi::start(const HttpOptions& options, ScanService& scans,
                                                GarmentService& garments, Store& store, EventBus& events) {
  auto files = StaticFiles::scan(options.uiFolder);
  if (!files) return fail(files.error());
  auto impl = std::make_unique<Impl>(options, scans, garments, store, events, std::move(*files));
  if (auto ok = impl->listen(); !ok) return fail(ok.error());
  return std::unique_ptr<HttpApi>(new HttpApi(std::move(impl)));
}

int HttpApi::port() const { return impl_->kioskPort; }

std::optional<int> HttpApi::downloadsPort() const {
  if (!impl_->downloads) return std::nullopt;
  return impl_->downloads->port();
}

bool HttpApi::answers(std::chrono::milliseconds timeout) const {
  return impl_->kiosk && impl_->kiosk->answers("/api/v1/status", timeout);
}

void HttpApi::stop() {
  if (!impl_) return;
  if (impl_->downloads) impl_->downloads->stop();
  if (impl_->kiosk) impl_->kiosk->stop();
}

}  // namespace scanstation::server
