// What the daemon answers to requests it must refuse: malformed, oversized, unknown, the wrong
// method, the wrong token or none. Always a JSON error with the right status; never a crash.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <regex>

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

using nlohmann::json;

// The status and the error code of a JSON error response, as "401 unauthorized".
std::string errorOf(const httplib::Result& response) {
  if (!response) return "no response: " + httplib::to_string(response.error());
  const json body = json::parse(response->body, nullptr, false);
  if (!body.is_object() || !body.contains("error") || !body["error"].contains("message"))
    return std::to_string(response->status) + " without a JSON error: " + response->body;
  return std::to_string(response->status) + " " + body["error"]["code"].get<std::string>();
}

// Sends raw bytes on a new connection and reads whatever comes back until the daemon closes it.
std::string rawExchange(int port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(std::uint16_t(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
    (void)::write(fd, bytes.data(), bytes.size());
    ::shutdown(fd, SHUT_WR);
    char buffer[4096];
    ssize_t n;
    while ((n = ::read(fd, buffer, sizeof buffer)) > 0) answer.append(buffer, std::size_t(n));
  }
  ::close(fd);
  return answer;
}

class DaemonRequests : public DaemonTest {
 protected:
  void SetUp() override {
    daemon_ = start(settings());
    ASSERT_TRUE(daemon_->running()) << daemon_->log();
  }
  httplib::Client client() const { return daemon_->client(); }
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(DaemonRequests, MalformedBodiesAreRefusedWithTheReason) {
  httplib::Client c = client();
  for (const char* body :
       {"{\"consent\": tru", "[1, 2]", "", "\"consent\"", R"({"consent": "yes"})", R"({"consent": 1})",
        R"({"consent": true})", R"({"consent": true, "consent_version": ""})", R"({"consent": true, "padding": 1})"}) {
    auto response = c.Post("/api/v1/scans", body, "application/json");
    EXPECT_EQ(errorOf(response), "400 bad_request") << body;
    if (response) {
      EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans", 400, response->body));
    }
  }
  for (const char* body : {"{}", R"({"consent": false})", R"({"consent": false, "consent_version": "2026-12"})"}) {
    auto response = c.Post("/api/v1/scans", body, "application/json");
    EXPECT_EQ(errorOf(response), "400 consent_required") << body;
  }
  auto status = c.Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(json::parse(status->body)["station"]["state"], "idle") << "no scan was started by any of them";
}

TEST_F(DaemonRequests, AnOversizedBodyIs413) {
  const std::string huge = R"({"consent": true, "padding": ")" + std::string(8192, 'x') + "\"}";
  auto response = client().Post("/api/v1/scans", huge, "application/json");
  EXPECT_EQ(errorOf(response), "413 payload_too_large");
  if (response) {
    EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans", 413, response->body));
  }
}

TEST_F(DaemonRequests, UnknownPathsAndIdsAre404AndOtherMethods405) {
  httplib::Client c = client();
  EXPECT_EQ(errorOf(c.Get("/api/v1/nothing-here")), "404 not_found");
  EXPECT_EQ(errorOf(c.Get("/api/v1/scans/0123456789abcdef0123456789abcdef", authorization(kOperatorToken))),
            "404 not_found");
  EXPECT_EQ(errorOf(c.Get("/api/v1/scans/..%2F..%2Fetc", authorization(kOperatorToken))), "404 not_found");
  auto put = c.Put("/api/v1/scans", "{}", "application/json");
  EXPECT_EQ(errorOf(put), "405 method_not_allowed");
  if (put) {
    EXPECT_EQ(put->get_header_value("Allow"), "POST");
  }
  EXPECT_EQ(errorOf(c.Delete("/api/v1/status")), "405 method_not_allowed");
  EXPECT_EQ(errorOf(c.Post("/api/v1/scans/0123456789abcdef0123456789abcdef", "{}", "application/json")),
            "405 method_not_allowed");
}

TEST_F(DaemonRequests, GarbageOnTheSocketLeavesTheDaemonServing) {
  // The start of a TLS handshake (with a NUL in it), to a plain-HTTP port.
  static constexpr char kTlsHello[] = "\x16\x03\x01\x02\x00garbage\r\n\r\n";
  for (const std::string& bytes :
       {std::string(kTlsHello, sizeof kTlsHello - 1), std::string("GET / HTTP/9.9\r\n\r\n"),
        std::string("POST /api/v1/scans HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n"),
        std::string("GET /api/v1/status HTTP/1.1\r\nHost: x\r\n") + std::string(20000, 'h') + "\r\n\r\n"})
    rawExchange(daemon_->port(), bytes);
  auto status = client().Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
}

TEST_F(DaemonRequests, EveryApiAnswerSaysHowLongTheDaemonTookOverIt) {
  httplib::Client c = client();
  for (const auto& response : {c.Get("/api/v1/status"), c.Post("/api/v1/scans", "{}", "application/json")}) {
    ASSERT_TRUE(response);
    const std::string timing = response->get_header_value("Server-Timing");
    std::smatch duration;
    ASSERT_TRUE(std::regex_match(timing, duration, std::regex(R"(handler;dur=(\d+\.\d))"))) << "'" << timing << "'";
    EXPECT_LT(std::stod(duration[1]), 60000.0);
  }
}

TEST_F(DaemonRequests, TheUiIsServedAtTheRootAndItsScriptsUncompressed) {
  auto page = client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("app/main.js"), std::string::npos) << "the page loads the touch UI";
  // A browser that accepts brotli gets the scripts as they are: compressing three.js per request takes seconds.
  httplib::Client c = client();
  c.set_decompress(false);
  auto script = c.Get("/app/main.js", {{"Accept-Encoding", "br, gzip"}});
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_FALSE(script->has_header("Content-Encoding"));
  EXPECT_NE(script->body.find("new BodyViewer"), std::string::npos) << script->body.substr(0, 200);
}

TEST_F(DaemonRequests, OperatorEndpointsNeedTheOperatorsToken) {
  httplib::Client c = client();
  EventStream events(daemon_->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon_);
  for (const auto& [method, path] :
       std::vector<std::pair<std::string, std::string>>{{"GET", "/api/v1/operator/scans"},
                                                        {"DELETE", "/api/v1/operator/scans"},
                                                        {"POST", "/api/v1/operator/test-scan"},
                                                        {"GET", "/api/v1/operator/audit"}}) {
    auto send = [&](const httplib::Headers& headers) {
      if (method == "GET") return c.Get(path, headers);
      if (method == "DELETE") return c.Delete(path, headers);
      return c.Post(path, headers, "", "application/json");
    };
    const std::string what = method + " " + path;
    auto none = send({});
    EXPECT_EQ(errorOf(none), "401 unauthorized") << what;
    if (none) {
      EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer") << what;
      EXPECT_TRUE(conformsToApi(method, path, 401, none->body));
    }
    EXPECT_EQ(errorOf(send(authorization("not-the-operator-token"))), "401 unauthorized") << what;
    EXPECT_EQ(errorOf(send({{"Authorization", std::string("Basic ") + kOperatorToken}})), "401 unauthorized") << what;
    auto customer = send(authorization(scan.token));
    EXPECT_EQ(errorOf(customer), "403 forbidden") << what << ": a customer's token";
    if (customer) {
      EXPECT_TRUE(conformsToApi(method, path, 403, customer->body));
    }
  }
  auto list = c.Get("/api/v1/operator/scans", authorization(kOperatorToken));
  ASSERT_TRUE(list);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/operator/scans", list->status, list->body));
  EXPECT_EQ(json::parse(list->body)["scans"][0]["id"], scan.id);
  ASSERT_TRUE(events.waitForScanEnd(scan.id));
}

TEST_F(DaemonRequests, ACustomerReadsAndDeletesOnlyItsOwnScan) {
  EventStream events(daemon_->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse mine = postScan(*daemon_);
  ASSERT_TRUE(events.waitForScanEnd(mine.id));
  auto test = client().Post("/api/v1/operator/test-scan", authorization(kOperatorToken), "", "application/json");
  ASSERT_TRUE(test);
  EXPECT_EQ(test->status, 202);
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/operator/test-scan", 202, test->body));
  const std::string other = json::parse(test->body)["scan"]["id"];
  EXPECT_FALSE(json::parse(test->body).contains("token")) << "a test scan has no customer";
  ASSERT_TRUE(events.waitForScanEnd(other));

  httplib::Client c = client();
  for (const std::string& path :
       {"/api/v1/scans/" + other, "/api/v1/scans/" + other + "/measurements", "/api/v1/scans/" + other + "/body.glb"}) {
    EXPECT_EQ(errorOf(c.Get(path, authorization(mine.token))), "403 forbidden") << path;
    EXPECT_EQ(errorOf(c.Get(path)), "401 unauthorized") << path;
  }
  EXPECT_EQ(errorOf(c.Delete("/api/v1/scans/" + other, authorization(mine.token))), "403 forbidden");
  auto own = c.Get("/api/v1/scans/" + mine.id, authorization(mine.token));
  ASSERT_TRUE(own);
  EXPECT_EQ(own->status, 200);
  // The operator reads any scan, and deletes all of them at once.
  auto byOperator = c.Get("/api/v1/scans/" + other, authorization(kOperatorToken));
  ASSERT_TRUE(byOperator);
  EXPECT_EQ(byOperator->status, 200);
  auto bulk = c.Delete("/api/v1/operator/scans", authorization(kOperatorToken));
  ASSERT_TRUE(bulk);
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/operator/scans", bulk->status, bulk->body));
  EXPECT_EQ(json::parse(bulk->body)["deleted"], 2);
  EXPECT_EQ(rowsOfScan(mine.id) + rowsOfScan(other), 0u);
  EXPECT_TRUE(std::filesystem::is_empty(dataFolder() / "scans"));
}

}  // namespace
}  // namespace scanstation::test
