// The rules every request meets before its route, alone: the kiosk's Host, Origin and body type,
// the links' Host, and the request bodies' shape limits, which refuse a hostile JSON before it is
// parsed.

#include <gtest/gtest.h>

#include "scanstation/server/api_requests.hpp"
#include "scanstation/server/route_path.hpp"
#include "scanstation/server/web_security.hpp"

namespace scanstation::server {
namespace {

HttpRequest kioskRequest(std::string method, std::map<std::string, std::string> headers, std::string body = "") {
  HttpRequest request;
  request.method = std::move(method);
  request.path = "/api/v1/scans";
  request.headers = std::move(headers);
  request.body = std::move(body);
  return request;
}

std::string refusal(const std::optional<HttpError>& error) {
  return error ? std::to_string(error->status) + " " + error->code : "allowed";
}

TEST(KioskRequests, AnswerTheStationsOwnHostOnly) {
  for (const char* host : {"127.0.0.1:8080", "localhost:8080", "[::1]:8080", "127.0.0.2:8080"})
    EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("GET", {{"host", host}}), 8080)), "allowed") << host;
  for (const char* host : {"attacker.example:8080", "127.0.0.1:8081", "127.0.0.1", "127.attacker.example:8080", "[::1",
                           "127.0.0.1:0", "localhost:80800", "192.168.1.20:8080"})
    EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("GET", {{"host", host}}), 8080)), "403 host_not_allowed") << host;
  EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("GET", {{"host", "127.0.0.1"}}), 80)), "allowed")
      << "port 80 need not be written";
  EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("GET", {}), 8080)), "400 bad_request");
}

TEST(KioskRequests, TakeChangesFromTheirOwnPageAndInJsonOnly) {
  const std::map<std::string, std::string> own = {{"host", "127.0.0.1:8080"},
                                                  {"content-type", "application/json; charset=utf-8"}};
  EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("POST", own, "{}"), 8080)), "allowed");
  auto with = [&](std::string name, std::string value) {
    auto headers = own;
    headers[name] = value;
    return kioskRequest("POST", headers, "{}");
  };
  EXPECT_EQ(refusal(checkKioskRequest(with("origin", "http://127.0.0.1:8080"), 8080)), "allowed");
  EXPECT_EQ(refusal(checkKioskRequest(with("origin", "http://attacker.example"), 8080)), "403 origin_not_allowed");
  EXPECT_EQ(refusal(checkKioskRequest(with("origin", "null"), 8080)), "403 origin_not_allowed");
  EXPECT_EQ(refusal(checkKioskRequest(with("sec-fetch-site", "cross-site"), 8080)), "403 origin_not_allowed");
  EXPECT_EQ(refusal(checkKioskRequest(with("sec-fetch-site", "same-origin"), 8080)), "allowed");
  for (const char* type :
       {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x", "", "application/jsonx"})
    EXPECT_EQ(refusal(checkKioskRequest(with("content-type", type), 8080)), "415 unsupported_media_type") << type;
  EXPECT_EQ(refusal(checkKioskRequest(kioskRequest("POST", {{"host", "127.0.0.1:8080"}}), 8080)), "allowed")
      << "no body, no type";
  EXPECT_EQ(refusal(checkKioskRequest(
                kioskRequest("GET", {{"host", "127.0.0.1:8080"}, {"origin", "http://attacker.example"}}), 8080)),
            "allowed")
      << "a read from another page gets nothing it can see (no CORS)";
}

TEST(DownloadRequests, NameTheLinksHostWhenOneIsGiven) {
  HttpRequest request;
  request.headers["host"] = "Booth-2.local:8443";
  EXPECT_EQ(refusal(checkDownloadsRequest(request, {"booth-2.local:8443"})), "allowed");
  EXPECT_EQ(refusal(checkDownloadsRequest(request, {"booth-3.local:8443"})), "421 host_not_allowed");
  EXPECT_EQ(refusal(checkDownloadsRequest(request, {})), "allowed") << "behind a proxy, which names the host";
}

TEST(RequestJson, IsRefusedBeyondItsDepthAndListLimits) {
  EXPECT_TRUE(parseRequestJson(std::string(64, '[') + std::string(64, ']')));
  const auto deep = parseRequestJson(std::string(65, '[') + std::string(65, ']'));
  ASSERT_FALSE(deep);
  EXPECT_NE(deep.error().message.find("nests deeper than 64 levels (at byte 64)"), std::string::npos)
      << deep.error().message;
  // Brackets inside strings are text, not nesting.
  EXPECT_TRUE(parseRequestJson("{\"a\": \"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"}"));
  std::string list = "[1";
  for (std::size_t i = 1; i < kMaxJsonEntries; ++i) list += ",1";
  EXPECT_TRUE(parseRequestJson(list + "]"));
  const auto longList = parseRequestJson(list + ",1]");
  ASSERT_FALSE(longList);
  EXPECT_NE(longList.error().message.find("more than 200000 entries"), std::string::npos) << longList.error().message;
  EXPECT_FALSE(parseRequestJson("{\"a\": \"\xC0\"}")) << "not UTF-8";
}

TEST(ScanStart, NeedsConsentAndTheVersionOfItsText) {
  const auto given = scanStartFromJson(R"({"consent": true, "consent_version": "2026-12", "field_recording": true})");
  ASSERT_TRUE(given);
  EXPECT_TRUE(given->consent);
  EXPECT_EQ(given->consentVersion, "2026-12");
  EXPECT_TRUE(given->fieldRecording);
  EXPECT_FALSE(scanStartFromJson(R"({"consent": false})")->consent);
  for (const char* bad :
       {R"({"consent": true})", R"({"consent": "yes"})", R"({"consent": true, "consent_version": "with space"})",
        R"({"consent": true, "consent_version": 7})", R"({"consent": true, "consent_version": "v", "extra": 1})", "[]",
        ""})
    EXPECT_FALSE(scanStartFromJson(bad)) << bad;
  EXPECT_FALSE(testScanFromJson(R"({"keep_frames": "yes"})"));
  EXPECT_TRUE(testScanFromJson("")->keepFrames == false);
  EXPECT_TRUE(testScanFromJson(R"({"keep_frames": true})")->keepFrames);
}

TEST(RoutePaths, MatchSegmentBySegmentAndCaptureThePlaceholders) {
  std::vector<std::string> captures;
  EXPECT_TRUE(
      matchRoutePath("/api/v1/scans/{id}/garments/{gid}.glb", "/api/v1/scans/ab12/garments/cd34.glb", captures));
  EXPECT_EQ(captures, (std::vector<std::string>{"ab12", "cd34"}));
  EXPECT_TRUE(matchRoutePath("/api/v1/scans/{id}/garments/{gid}", "/api/v1/scans/ab12/garments/cd34", captures));
  EXPECT_EQ(captures, (std::vector<std::string>{"ab12", "cd34"}));
  for (const char* path :
       {"/api/v1/scans/ab12/garments/cd34.glb/", "/api/v1/scans/ab12/garments/.glb", "/api/v1/scans/../garments/x.glb",
        "/api/v1/scans/ab12/garments/c.d.glb", "/api/v1/scans//garments/cd34.glb",
        "api/v1/scans/ab12/garments/cd34.glb", "/api/v1/scans/ab12/garments", "", "/"})
    EXPECT_FALSE(matchRoutePath("/api/v1/scans/{id}/garments/{gid}.glb", path, captures)) << path;
  EXPECT_FALSE(matchRoutePath("/share/{token}", "/share/..", captures));
  // Linear in a hostile path, however long.
  EXPECT_FALSE(matchRoutePath("/share/{token}/scene.glb", "/share/" + std::string(1 << 20, 'a') + "/x", captures));
}

}  // namespace
}  // namespace scanstation::server
