// Download links for a customer's phone: off unless the config gives them a listener of their own
// and an https:// address; a link opens that scan's scene and measurements, byte for byte what the
// customer's token gets, and nothing else; it ends with its scan, with the customer's Finish, and
// with its time; its listener answers links only (GET), over TLS when it has its own certificate;
// and the kiosk's listener answers no link.

#include <sys/wait.h>

#include <cstdlib>
#include <optional>
#include <thread>

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

using nlohmann::json;

// The path of a link's URL (https://HOST[:PORT]/share/TOKEN).
std::string pathOf(const std::string& url) { return url.substr(url.find("/share/")); }

TEST_F(DaemonWithAScan, DownloadLinksAreOffUnlessTheConfigGivesThemAListener) {
  httplib::Client c = daemon_->client();
  const json status = parse(c.Get("/api/v1/status"));
  EXPECT_EQ(status["downloads"]["share"], false) << status.dump();
  auto share = c.Post("/api/v1/scans/" + scan_.id + "/share", customer(), "", "application/json");
  ASSERT_TRUE(share);
  EXPECT_EQ(share->status, 409);
  EXPECT_EQ(parse(share)["error"]["code"], "sharing_off");
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans/{id}/share", share->status, share->body));
}

// Links behind an HTTPS reverse proxy on the station: the listener on loopback, plain HTTP.
class DaemonShares : public DaemonWithAScan {
 protected:
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = settings();
    s.downloadsListen = "127.0.0.1:0";
    return s;
  }
  // A phone, as the proxy passes it on.
  httplib::Client phone() const {
    httplib::Client c("127.0.0.1", daemon_->downloadsPort());
    c.set_read_timeout(std::chrono::seconds(60));
    return c;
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
    EXPECT_TRUE(url.starts_with("https://booth.test/share/")) << url;
    return pathOf(url);
  }
};

TEST_F(DaemonShares, ALinkOpensTheScansDownloadsAndNothingElse) {
  const std::string link = newLink();
  ASSERT_FALSE(link.empty());
  httplib::Client c = daemon_->client();
  httplib::Client p = phone();
  EXPECT_EQ(parse(c.Get("/api/v1/status"))["downloads"]["share"], true);

  // The page a phone opens: a link to each file, for a person, kept nowhere on the way.
  auto page = p.Get(link);
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("works for 15 minutes more"), std::string::npos) << page->body;
  EXPECT_EQ(page->get_header_value("Cache-Control"), "no-store");
  EXPECT_EQ(page->get_header_value("Referrer-Policy"), "no-referrer");
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page->body.find(dataFolder().string()), std::string::npos) << "no server path on the page";
  // Each file as the customer's token gets it, as a download.
  for (const auto& [file, own] :
       std::vector<std::pair<std::string, std::string>>{{"scene.glb", "scene.glb"},
                                                        {"scene.obj", "scene.obj"},
                                                        {"scene.mtl", "scene.mtl"},
                                                        {"measurements.json", "measurements"}}) {
    EXPECT_NE(page->body.find("href=\"" + link + "/" + file + "\""), std::string::npos) << file;
    auto shared = p.Get(link + "/" + file);
    ASSERT_TRUE(shared);
    EXPECT_EQ(shared->status, 200) << file << ": " << shared->body.substr(0, 200);
    EXPECT_EQ(shared->get_header_value("Cache-Control"), "no-store") << file;
    EXPECT_EQ(shared->get_header_value("Content-Disposition"), "attachment; filename=\"" + file + "\"");
    auto direct = c.Get("/api/v1/scans/" + scan_.id + "/" + own, customer());
    ASSERT_TRUE(direct);
    EXPECT_TRUE(shared->body == direct->body) << file << " differs from what the customer's token gets";
  }
  EXPECT_EQ(p.Get(link + "/scene.glb")->body.substr(0, 4), "glTF");
  // The kiosk's listener has no links, and the links' listener nothing else.
  EXPECT_EQ(c.Get(link)->status, 404);
  for (const std::string& path :
       {std::string("/"), std::string("/app/main.js"), std::string("/api/v1/status"), "/api/v1/scans/" + scan_.id}) {
    auto none = p.Get(path, customer());
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 404) << path;
    EXPECT_EQ(none->body.find("\"state\""), std::string::npos) << path << ": " << none->body;
  }
  // Nor does anything answer behind a path that starts as a link's.
  for (const std::string& trick :
       std::vector<std::string>{link + "/../../../api/v1/scans/" + scan_.id, "/share/%2e%2e/api/v1/status",
                                "/share/x/..%2F..%2Fapi/v1/status", "/share/" + scan_.token, "/share/%FF/x"}) {
    auto refused = p.Get(trick, customer());
    ASSERT_TRUE(refused) << trick;
    EXPECT_EQ(refused->status, 404) << trick;
    EXPECT_EQ(refused->body.find("\"state\""), std::string::npos) << trick << ": " << refused->body;
  }
  // It takes GET only, and reads no body.
  auto post = p.Post("/api/v1/scans", R"({"consent": true, "consent_version": "2026-12"})", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);

  // The link's secret is no bearer token: it opens neither the scan nor its garments.
  const std::string secret = link.substr(link.rfind('/') + 1);
  EXPECT_EQ(c.Get("/api/v1/scans/" + scan_.id, authorization(secret))->status, 401);
  EXPECT_EQ(c.Delete("/api/v1/scans/" + scan_.id, authorization(secret))->status, 401);
  EXPECT_EQ(p.Get(link + "/body/scan.ply")->status, 404);

  // The audit says who asked for it, and each file a phone took.
  const json audit = parse(c.Get("/api/v1/operator/audit", authorization(kOperatorToken)));
  std::size_t created = 0, downloads = 0;
  for (const json& entry : audit["entries"]) {
    created += entry["action"] == "share-link-created" && entry["scan"] == scan_.id;
    downloads += entry["action"] == "share-download" && entry["scan"] == scan_.id;
  }
  EXPECT_EQ(created, 1u) << audit.dump();
  EXPECT_EQ(downloads, 5u) << "four files, and the glb again: " << audit.dump();
}

TEST_F(DaemonShares, FinishEndsTheScansLinks) {
  const std::string first = newLink(), second = newLink();
  ASSERT_FALSE(first.empty());
  httplib::Client p = phone();
  EXPECT_EQ(p.Get(first)->status, 200);
  auto revoked = daemon_->client().Delete("/api/v1/scans/" + scan_.id + "/share", customer());
  ASSERT_TRUE(revoked);
  EXPECT_EQ(revoked->status, 200);
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}/share", revoked->status, revoked->body));
  EXPECT_EQ(parse(revoked)["revoked"], 2);
  for (const std::string& link : {first, second}) EXPECT_EQ(p.Get(link)->status, 404) << link;
  // A fourth link pushes out the oldest: at most three work at once.
  const std::string a = newLink(), b = newLink(), c = newLink(), d = newLink();
  EXPECT_EQ(p.Get(a)->status, 404);
  for (const std::string& link : {b, c, d}) EXPECT_EQ(p.Get(link)->status, 200) << link;
}

TEST_F(DaemonShares, ALinkThatOpensNothingSaysSoOnAPage) {
  httplib::Client c = daemon_->client();
  httplib::Client p = phone();
  const std::string link = newLink();
  ASSERT_FALSE(link.empty());
  for (const std::string& path :
       {std::string("/share/0123456789abcdef0123456789abcdef"), std::string("/share/x/scene.glb")}) {
    auto none = p.Get(path);
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 404) << path;
    EXPECT_EQ(none->get_header_value("Content-Type"), "text/html; charset=utf-8") << path;
    EXPECT_NE(none->body.find("This link has ended"), std::string::npos) << none->body;
  }
  // Deleting the scan ends its links at once.
  ASSERT_EQ(c.Delete("/api/v1/scans/" + scan_.id, customer())->status, 200);
  for (const std::string& path : {link, link + "/scene.glb", link + "/measurements.json"}) {
    auto ended = p.Get(path);
    ASSERT_TRUE(ended);
    EXPECT_EQ(ended->status, 404) << path;
    EXPECT_NE(ended->body.find("when the scan is deleted"), std::string::npos) << ended->body;
  }
}

class DaemonSharesBriefly : public DaemonShares {
 protected:
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = DaemonShares::daemonSettings();
    s.shareLinkSeconds = 30;
    return s;
  }
};

TEST_F(DaemonSharesBriefly, ALinkSaysHowLongItWorks) {
  auto share = daemon_->client().Post("/api/v1/scans/" + scan_.id + "/share", customer(), "", "application/json");
  ASSERT_TRUE(share && share->status == 201);
  EXPECT_EQ(parse(share)["link_seconds"], 30);
  const json link = parse(share);
  EXPECT_NEAR(
      double(link["expires_at_ms"].get<std::int64_t>() -
             std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
                 .count()),
      30'000.0, 5'000.0);
  auto page = phone().Get(pathOf(link["url"]));
  ASSERT_TRUE(page);
  // 30 s, less the moment it took to ask.
  EXPECT_TRUE(page->body.find("works for 30 seconds more") != std::string::npos ||
              page->body.find("works for 29 seconds more") != std::string::npos)
      << page->body;
}

// A self-signed certificate for booth.test, made the way an installer would (openssl).
struct TlsFiles {
  std::filesystem::path certificate, key;
};
std::optional<TlsFiles> makeCertificate(const std::filesystem::path& folder) {
  TlsFiles files{folder / "booth.crt", folder / "booth.key"};
  const std::string command =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 -subj /CN=booth.test "
      "-addext subjectAltName=DNS:booth.test -keyout " +
      files.key.string() + " -out " + files.certificate.string() + " >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return std::nullopt;
  std::filesystem::permissions(files.key, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  return files;
}

TEST_F(DaemonTest, OnTheNetworkLinksAreServedOverTlsOnly) {
  const auto tls = makeCertificate(temp_.path());
  if (!tls) GTEST_SKIP() << "openssl could not make a certificate here";
  DaemonSettings s = settings();
  s.downloadsListen = "127.0.0.1:0";
  s.publicUrl = "https://booth.test";
  s.tlsCertificate = tls->certificate;
  s.tlsKey = tls->key;
  auto daemon = start(s);
  ASSERT_TRUE(daemon->running()) << daemon->log();
  const StartedScanResponse scan = postScan(*daemon);
  EventStream events(daemon->port());
  ASSERT_TRUE(events.waitForScanEnd(scan.id));
  auto share =
      daemon->client().Post("/api/v1/scans/" + scan.id + "/share", authorization(scan.token), "", "application/json");
  ASSERT_TRUE(share && share->status == 201) << (share ? share->body : "no response");
  const std::string link = pathOf(parse(share)["url"]);

  // A phone that trusts the station's certificate, and names the host the link names.
  httplib::SSLClient phone("127.0.0.1", daemon->downloadsPort());
  phone.set_ca_cert_path(tls->certificate.c_str());
  phone.enable_server_certificate_verification(false);  // the certificate names booth.test, not 127.0.0.1
  auto page = phone.Get(link, {{"Host", "booth.test"}});
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Strict-Transport-Security"), "max-age=31536000");
  auto glb = phone.Get(link + "/scene.glb", {{"Host", "booth.test"}});
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->body.substr(0, 4), "glTF");
  // A page of another name that points here (DNS rebinding) gets nothing.
  auto rebound = phone.Get(link, {{"Host", "attacker.example"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 421);
  // Plain HTTP to the TLS port is no download.
  httplib::Client plain("127.0.0.1", daemon->downloadsPort());
  plain.set_read_timeout(std::chrono::seconds(5));
  auto refused = plain.Get(link);
  EXPECT_TRUE(!refused || refused->status != 200);
}

}  // namespace
}  // namespace scanstation::test
