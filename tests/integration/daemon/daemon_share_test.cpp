// Download links for a customer's phone, over HTTP: off unless the config names the station's
// address on the network; a link opens that scan's scene and measurements, byte for byte what the
// customer's token gets, and nothing else; it ends with its scan; and from the network, only
// links answer.

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <optional>
#include <thread>

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

using nlohmann::json;

// This machine's first IPv4 address that is not loopback, as the shop's network would see it.
std::optional<std::string> networkAddress() {
  ifaddrs* all = nullptr;
  if (::getifaddrs(&all) != 0) return std::nullopt;
  std::optional<std::string> found;
  for (const ifaddrs* a = all; a != nullptr && !found; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN];
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
    if (!std::string(text).starts_with("127.")) found = text;
  }
  ::freeifaddrs(all);
  return found;
}

// The path of a link's URL (http://HOST:PORT/share/TOKEN).
std::string pathOf(const std::string& url) { return url.substr(url.find("/share/")); }

TEST_F(DaemonWithAScan, DownloadLinksAreOffUnlessTheConfigNamesTheStationsAddress) {
  httplib::Client c = daemon_->client();
  const json status = parse(c.Get("/api/v1/status"));
  EXPECT_EQ(status["downloads"]["share"], false) << status.dump();
  auto share = c.Post("/api/v1/scans/" + scan_.id + "/share", customer(), "", "application/json");
  ASSERT_TRUE(share);
  EXPECT_EQ(share->status, 409);
  EXPECT_EQ(parse(share)["error"]["code"], "sharing_off");
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans/{id}/share", share->status, share->body));
}

class DaemonShares : public DaemonWithAScan {
 protected:
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = settings();
    s.shareHost = "127.0.0.1";
    return s;
  }
  // A new link, checked against the API document.
  std::string newLink() const {
    auto share = daemon_->client().Post("/api/v1/scans/" + scan_.id + "/share", customer(), "", "application/json");
    EXPECT_TRUE(share && share->status == 201) << (share ? share->body : "no response");
    if (!share || share->status != 201) return "";
    EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans/{id}/share", share->status, share->body));
    const json link = parse(share);
    EXPECT_EQ(link["link_seconds"], 900);
    const std::string url = link["url"];
    EXPECT_TRUE(url.starts_with("http://127.0.0.1:" + std::to_string(daemon_->port()) + "/share/")) << url;
    return pathOf(url);
  }
};

TEST_F(DaemonShares, ALinkOpensTheScansDownloadsAndNothingElse) {
  const std::string link = newLink();
  ASSERT_FALSE(link.empty());
  httplib::Client c = daemon_->client();
  EXPECT_EQ(parse(c.Get("/api/v1/status"))["downloads"]["share"], true);

  // The page a phone opens: a link to each file, for a person.
  auto page = c.Get(link);
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("works for 15 minutes more"), std::string::npos) << page->body;
  // Each file as the customer's token gets it, as a download.
  for (const auto& [file, own] : std::vector<std::pair<std::string, std::string>>{
           {"scene.glb", "scene.glb"}, {"scene.obj", "scene.obj"}, {"scene.mtl", "scene.mtl"}, {"measurements.json", "measurements"}}) {
    EXPECT_NE(page->body.find("href=\"" + link + "/" + file + "\""), std::string::npos) << file;
    auto shared = c.Get(link + "/" + file);
    ASSERT_TRUE(shared);
    EXPECT_EQ(shared->status, 200) << file << ": " << shared->body.substr(0, 200);
    EXPECT_EQ(shared->get_header_value("Content-Disposition"), "attachment; filename=\"" + file + "\"");
    auto direct = c.Get("/api/v1/scans/" + scan_.id + "/" + own, customer());
    ASSERT_TRUE(direct);
    EXPECT_TRUE(shared->body == direct->body) << file << " differs from what the customer's token gets";
  }
  EXPECT_EQ(c.Get(link + "/scene.glb")->body.substr(0, 4), "glTF");

  // The link's secret is no bearer token: it opens neither the scan nor its garments.
  const std::string secret = link.substr(link.rfind('/') + 1);
  EXPECT_EQ(c.Get("/api/v1/scans/" + scan_.id, authorization(secret))->status, 401);
  EXPECT_EQ(c.Delete("/api/v1/scans/" + scan_.id, authorization(secret))->status, 401);
  EXPECT_EQ(c.Get(link + "/body/scan.ply")->status, 404);

  // The audit says who asked for it.
  const json audit = parse(c.Get("/api/v1/operator/audit", authorization(kOperatorToken)));
  bool logged = false;
  for (const json& entry : audit["entries"]) logged |= entry["action"] == "share-link-created" && entry["scan"] == scan_.id;
  EXPECT_TRUE(logged) << audit.dump();
}

TEST_F(DaemonShares, ALinkThatOpensNothingSaysSoOnAPage) {
  httplib::Client c = daemon_->client();
  const std::string link = newLink();
  ASSERT_FALSE(link.empty());
  for (const std::string& path : {std::string("/share/0123456789abcdef0123456789abcdef"), std::string("/share/x/scene.glb")}) {
    auto none = c.Get(path);
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 404) << path;
    EXPECT_EQ(none->get_header_value("Content-Type"), "text/html; charset=utf-8") << path;
    EXPECT_NE(none->body.find("This link has ended"), std::string::npos) << none->body;
  }
  // Deleting the scan ends its links at once.
  ASSERT_EQ(c.Delete("/api/v1/scans/" + scan_.id, customer())->status, 200);
  for (const std::string& path : {link, link + "/scene.glb", link + "/measurements.json"}) {
    auto ended = c.Get(path);
    ASSERT_TRUE(ended);
    EXPECT_EQ(ended->status, 404) << path;
    EXPECT_NE(ended->body.find("ends when its scan is deleted"), std::string::npos) << ended->body;
  }
}

class DaemonSharesBriefly : public DaemonShares {
 protected:
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = DaemonShares::daemonSettings();
    s.shareLinkSeconds = 1;
    return s;
  }
};

TEST_F(DaemonSharesBriefly, ALinkEndsWhenItsTimeIsUp) {
  auto share = daemon_->client().Post("/api/v1/scans/" + scan_.id + "/share", customer(), "", "application/json");
  ASSERT_TRUE(share && share->status == 201);
  EXPECT_EQ(parse(share)["link_seconds"], 1);
  const std::string link = pathOf(parse(share)["url"]);
  EXPECT_EQ(daemon_->client().Get(link)->status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  auto ended = daemon_->client().Get(link + "/scene.glb");
  ASSERT_TRUE(ended);
  EXPECT_EQ(ended->status, 404);
  EXPECT_NE(ended->body.find("A link works for 1 second"), std::string::npos) << ended->body;
}

TEST_F(DaemonTest, FromTheNetworkOnlyDownloadLinksAnswer) {
  const auto address = networkAddress();
  if (!address) GTEST_SKIP() << "this machine has no network address but loopback";
  DaemonSettings s = settings();
  s.listenHost = "0.0.0.0";
  s.shareHost = *address;
  auto daemon = start(s);
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon);
  ASSERT_TRUE(events.waitForScanEnd(scan.id));
  auto share = daemon->client().Post("/api/v1/scans/" + scan.id + "/share", authorization(scan.token), "", "application/json");
  ASSERT_TRUE(share && share->status == 201) << (share ? share->body : "no response");
  const std::string url = parse(share)["url"];
  EXPECT_TRUE(url.starts_with("http://" + *address + ":")) << url;

  // As a phone on the shop's network: the link answers, and nothing else does.
  httplib::Client phone(*address, daemon->port());
  auto page = phone.Get(pathOf(url));
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  for (const std::string& path : std::vector<std::string>{"/", "/app/main.js", "/api/v1/status", "/api/v1/scans/" + scan.id}) {
    auto refused = phone.Get(path, authorization(scan.token));
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 403) << path;
    EXPECT_EQ(parse(refused)["error"]["code"], "forbidden") << path;
  }
  EXPECT_EQ(phone.Post("/api/v1/scans", R"({"consent": true})", "application/json")->status, 403);
  // Nor does the API behind a path that starts as a link's.
  for (const std::string& trick : std::vector<std::string>{pathOf(url) + "/../../../api/v1/scans/" + scan.id, "/share/%2e%2e/api/v1/status",
                                                    "/share/x/..%2F..%2Fapi/v1/status", "/share/" + scan.token}) {
    auto refused = phone.Get(trick, authorization(scan.token));
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 404) << trick;
    EXPECT_EQ(refused->body.find("\"state\""), std::string::npos) << trick << ": " << refused->body;
  }
  // The station itself still has everything.
  EXPECT_EQ(daemon->client().Get("/api/v1/status")->status, 200);
}

}  // namespace
}  // namespace scanstation::test
