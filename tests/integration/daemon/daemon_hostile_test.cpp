// The daemon as an attacker on the shop's network, or a hostile page open on the kiosk, would try
// it: raw sockets on loopback only, every request of the security review (docs/security.md) refused
// with a 4xx or dropped, nothing crashing, and the kiosk's own status answering while slow clients
// and an endless upload hit the download links' listener. CTest label: hostile.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <thread>

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A connection from `source` (a loopback address: 127.0.0.N stand for the shop's phones).
int connectFrom(const std::string& source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in from{}, to{};
  from.sin_family = to.sin_family = AF_INET;
  ::inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  to.sin_port = htons(std::uint16_t(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `bytes`, then reads what comes back until the daemon closes or `wait` passes quietly.
std::string exchange(int port, const std::string& bytes,
                     std::chrono::milliseconds wait = std::chrono::milliseconds(10'000)) {
  const int fd = connectFrom("127.0.0.1", port);
  if (fd < 0) return "";
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the daemon answered and closed before taking it all: as it should
    sent += std::size_t(n);
  }
  std::string answer;
  char buffer[4096];
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, int(wait.count())) == 1) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    answer.append(buffer, std::size_t(n));
  }
  ::close(fd);
  return answer;
}

// "HTTP/1.1 404 ..." -> 404; 0 when nothing came back (the connection was dropped).
int statusOf(const std::string& answer) {
  if (!answer.starts_with("HTTP/1.")) return 0;
  return std::atoi(answer.c_str() + 9);
}

std::string request(const std::string& method, const std::string& path, int port, const std::string& headers = "",
                    const std::string& body = "") {
  return method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" + headers +
         (body.empty() ? "" : "Content-Length: " + std::to_string(body.size()) + "\r\n") + "Connection: close\r\n\r\n" +
         body;
}

std::size_t residentKilobytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.starts_with("VmRSS:")) return std::stoul(line.substr(6));
  return 0;
}

class DaemonUnderAttack : public DaemonWithAScan {
 protected:
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = settings();
    s.downloadsListen = "127.0.0.1:0";
    s.maxRequestBytes = 1 << 20;
    return s;
  }
  int kiosk() const { return daemon_->port(); }
  int links() const { return daemon_->downloadsPort(); }
  void expectStillServing() const {
    auto status = daemon_->client().Get("/api/v1/status");
    ASSERT_TRUE(status) << "the daemon stopped answering: " << daemon_->log();
    EXPECT_EQ(status->status, 200);
  }
};

TEST_F(DaemonUnderAttack, BytesThatAreNotUtf8InThePathAreA404NotACrash) {
  for (const std::string& path :
       {std::string("/%C0"), std::string("/%FF%FE"), std::string("/api/v1/%C0%AF"), std::string("/share/%FF/x")}) {
    const std::string answer = exchange(kiosk(), request("GET", path, kiosk()));
    EXPECT_EQ(statusOf(answer), 404) << path << ": " << answer.substr(0, 300);
    EXPECT_EQ(answer.find("\xC0"), std::string::npos) << "the path is not echoed";
    EXPECT_EQ(statusOf(exchange(links(), request("GET", path, links()))), 404) << path;
  }
  expectStillServing();
}

TEST_F(DaemonUnderAttack, DeeplyNestedJsonIsRefusedBeforeItIsParsed) {
  const std::string nested = std::string(60'000, '[') + std::string(60'000, ']');
  const std::string headers = "Authorization: Bearer " + scan_.token + "\r\nContent-Type: application/json\r\n";
  const std::string answer = exchange(kiosk(), request("POST", "/api/v1/scans/" + scan_.id + "/garments", kiosk(),
                                                       headers, "{\"strokes\": " + nested + "}"));
  EXPECT_EQ(statusOf(answer), 400) << answer.substr(0, 300);
  EXPECT_NE(answer.find("nests deeper than 64 levels"), std::string::npos) << answer.substr(0, 300);
  // And one list of too many entries.
  const std::string longList = "{\"strokes\": {\"hem\": [" + [] {
    std::string points;
    for (int i = 0; i < 200'001; ++i) points += i ? ",1" : "1";
    return points;
  }() + "]}}";
  const std::string list =
      exchange(kiosk(), request("POST", "/api/v1/scans/" + scan_.id + "/garments", kiosk(), headers, longList));
  EXPECT_EQ(statusOf(list), 400) << list.substr(0, 300);
  EXPECT_NE(list.find("more than 200000 entries"), std::string::npos) << list.substr(0, 300);
  expectStillServing();
}

TEST_F(DaemonUnderAttack, BodiesBeyondTheLimitInAnyFormAreRefusedUnread) {
  const std::string asJson = "Content-Type: application/json\r\n";
  // Chunked: no length to check up front, so not taken at all.
  EXPECT_EQ(
      statusOf(exchange(kiosk(), request("POST", "/api/v1/scans", kiosk(), asJson + "Transfer-Encoding: chunked\r\n") +
                                     "5\r\n{\"a\":\r\n0\r\n\r\n")),
      411);
  // Encoded: a small gzip that would inflate to gigabytes is never inflated.
  EXPECT_EQ(statusOf(exchange(kiosk(), request("POST", "/api/v1/scans", kiosk(), asJson + "Content-Encoding: gzip\r\n",
                                               "\x1f\x8b\x08"))),
            415);
  // A length over the limit: refused before a byte of the body is read.
  EXPECT_EQ(
      statusOf(exchange(kiosk(), request("POST", "/api/v1/scans", kiosk(), asJson + "Content-Length: 1073741824\r\n"))),
      413);
  // A request line or headers beyond the connection's memory: 414 or 431, or dropped.
  for (const std::string& huge :
       {request("GET", "/api/v1/status?" + std::string(100'000, 'a'), kiosk()),
        request("GET", "/api/v1/status", kiosk(), "X-Long: " + std::string(100'000, 'h') + "\r\n"),
        request("GET", "/api/v1/status", kiosk(), [] {
          std::string many;
          for (int i = 0; i < 20'000; ++i) many += "X-" + std::to_string(i) + ": v\r\n";
          return many;
        }())}) {
    const int status = statusOf(exchange(kiosk(), huge));
    EXPECT_TRUE(status == 0 || status == 414 || status == 431 || status == 413) << status;
  }
  // Headers that must come once, twice (request smuggling).
  EXPECT_EQ(statusOf(exchange(kiosk(), request("GET", "/api/v1/status", kiosk(), "Host: evil.example\r\n"))), 400);
  expectStillServing();
}

TEST_F(DaemonUnderAttack, OtherHostsOriginsAndBodyTypesAreRefused) {
  // DNS rebinding: a page of another name resolved to the station.
  const std::string rebound = "GET /api/v1/status HTTP/1.1\r\nHost: attacker.example:" + std::to_string(kiosk()) +
                              "\r\nConnection: close\r\n\r\n";
  EXPECT_EQ(statusOf(exchange(kiosk(), rebound)), 403);
  const std::string body = R"({"consent": true, "consent_version": "2026-12"})";
  // A form or no-cors fetch from another page can send text/plain only.
  EXPECT_EQ(
      statusOf(exchange(kiosk(), request("POST", "/api/v1/scans", kiosk(), "Content-Type: text/plain\r\n", body))),
      415);
  EXPECT_EQ(statusOf(exchange(kiosk(),
                              request("POST", "/api/v1/scans", kiosk(),
                                      "Content-Type: application/json\r\nOrigin: http://attacker.example\r\n", body))),
            403);
  EXPECT_EQ(
      statusOf(exchange(kiosk(), request("POST", "/api/v1/scans", kiosk(),
                                         "Content-Type: application/json\r\nSec-Fetch-Site: cross-site\r\n", body))),
      403);
  auto status = daemon_->client().Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(json::parse(status->body)["station"]["state"], "idle") << "no scan was started by any of them";
}

TEST_F(DaemonUnderAttack, EveryAnswerCarriesTheSecurityHeaders) {
  httplib::Client c = daemon_->client();
  for (const std::string& path :
       {std::string("/"), std::string("/app/main.js"), std::string("/api/v1/status"), std::string("/nothing")}) {
    auto response = c.Get(path);
    ASSERT_TRUE(response) << path;
    EXPECT_EQ(response->get_header_value("X-Content-Type-Options"), "nosniff") << path;
    EXPECT_EQ(response->get_header_value("Referrer-Policy"), "no-referrer") << path;
    EXPECT_EQ(response->get_header_value("X-Frame-Options"), "DENY") << path;
    EXPECT_NE(response->get_header_value("Content-Security-Policy").find("frame-ancestors 'none'"), std::string::npos)
        << path;
  }
  auto page = c.Get("/");
  const std::string policy = page->get_header_value("Content-Security-Policy");
  EXPECT_NE(policy.find("script-src 'self' 'sha256-"), std::string::npos) << "the import map by its hash: " << policy;
  EXPECT_EQ(policy.find("unsafe-inline"), std::string::npos) << policy;
  EXPECT_EQ(c.Get("/api/v1/status")->get_header_value("Cache-Control"), "no-store");
}

TEST_F(DaemonUnderAttack, OnlyTheUisOwnFilesAreServed) {
  httplib::Client c = daemon_->client();
  EXPECT_EQ(c.Get("/app/main.js")->status, 200);
  EXPECT_EQ(c.Get("/node_modules/three/build/three.module.js")->status, 200);
  for (const char* path :
       {"/package.json", "/package-lock.json", "/tests/unit/idle_timer.test.mjs", "/node_modules/three/package.json",
        "/node_modules/.package-lock.json", "/CMakeLists.txt", "/../README.md", "/app/../package.json", "/styles"})
    EXPECT_EQ(c.Get(path)->status, 404) << path;
}

TEST_F(DaemonTest, AFileOrFolderLinkedIntoTheUiIsNeverFollowed) {
  // A UI folder of its own, with a link to a secret among its scripts and a linked folder.
  const fs::path ui = temp_.path() / "ui";
  fs::create_directories(ui / "app");
  fs::copy_file(fs::path(SCANSTATION_SOURCE_DIR) / "ui/index.html", ui / "index.html");
  std::ofstream(ui / "app/main.js") << "export {};\n";
  std::ofstream(temp_.path() / "secret.js") << "the station's secret\n";
  fs::create_directory_symlink(temp_.path(), ui / "styles");
  fs::create_symlink(temp_.path() / "secret.js", ui / "app/linked.js");
  DaemonSettings s = settings();
  s.uiFolder = ui;
  auto own = start(s);
  ASSERT_TRUE(own->running()) << own->log();
  httplib::Client c = own->client();
  EXPECT_EQ(c.Get("/app/main.js")->status, 200);
  for (const char* path : {"/app/linked.js", "/styles/secret.js"}) {
    auto response = c.Get(path);
    ASSERT_TRUE(response);
    EXPECT_EQ(response->status, 404) << path;
    EXPECT_EQ(response->body.find("secret"), std::string::npos) << path;
  }
  // A link planted after the start opens nothing either.
  fs::remove(ui / "app/main.js");
  fs::create_symlink(temp_.path() / "secret.js", ui / "app/main.js");
  EXPECT_EQ(c.Get("/app/main.js")->status, 404);
}

TEST_F(DaemonUnderAttack, ThePublicStreamTellsNoScanOfAnyCustomer) {
  httplib::Client c("127.0.0.1", kiosk());
  std::string received;
  // From the first event the daemon still holds: this fixture's scan went through every state.
  c.Get("/api/v1/events", {{"Last-Event-ID", "0"}}, [&](const char* data, std::size_t length) {
    received.append(data, length);
    return received.find(": ping") == std::string::npos;  // once it waits for new events, it has replayed all
  });
  EXPECT_NE(received.find("event: hello"), std::string::npos) << received;
  EXPECT_EQ(received.find(scan_.id), std::string::npos) << received;
  EXPECT_EQ(received.find("event: scan"), std::string::npos) << received;
  // The scan's own stream, with its token, has them; another token's does not open it.
  std::string own;
  c.Get("/api/v1/scans/" + scan_.id + "/events", {{"Last-Event-ID", "0"}, {"Authorization", "Bearer " + scan_.token}},
        [&](const char* data, std::size_t length) {
          own.append(data, length);
          return own.find(": ping") == std::string::npos;
        });
  EXPECT_NE(own.find("\"state\":\"ready\""), std::string::npos) << own;
  EXPECT_EQ(c.Get("/api/v1/scans/" + scan_.id + "/events")->status, 401);
}

// How many audit entries of `action` the store holds, read from scans.db itself.
std::size_t auditEntries(const fs::path& dataFolder, const std::string& action) {
  sqlite3* db = nullptr;
  std::size_t count = 0;
  if (sqlite3_open_v2((dataFolder / "scans.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM audit WHERE action = ?", -1, &statement, nullptr) == SQLITE_OK) {
      sqlite3_bind_text(statement, 1, action.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(statement) == SQLITE_ROW) count = std::size_t(sqlite3_column_int64(statement, 0));
    }
    sqlite3_finalize(statement);
  }
  sqlite3_close_v2(db);
  return count;
}

TEST_F(DaemonUnderAttack, WrongTokensAreSlowedAndAudited) {
  httplib::Client c = daemon_->client();
  int refused = 0, locked = 0;
  for (int i = 0; i < 15; ++i) {
    auto response =
        c.Get("/api/v1/operator/scans", authorization("guess-" + std::to_string(i) + "-of-the-operators-token"));
    ASSERT_TRUE(response);
    refused += response->status == 401;
    locked += response->status == 429;
  }
  EXPECT_EQ(refused, 10);
  EXPECT_EQ(locked, 5);
  EXPECT_EQ(c.Get("/api/v1/operator/scans", authorization(kOperatorToken))->status, 429)
      << "while locked, no token is looked at";
  EXPECT_EQ(auditEntries(dataFolder(), "token-refused"), 9u);
  EXPECT_EQ(auditEntries(dataFolder(), "tokens-locked"), 1u);
}

// The kiosk's status while the links' listener is flooded: 200 slow connections from 200 addresses
// and an upload of 1 GB that never ends. The listeners are apart, so the kiosk keeps answering;
// the figures are printed beside the issue's target (50 ms).
TEST_F(DaemonUnderAttack, TheKioskKeepsAnsweringWhileTheNetworkListenerIsFlooded) {
  const std::size_t residentBefore = residentKilobytes(daemon_->pid());
  std::atomic<bool> stop = false;
  std::vector<int> slow;
  for (int i = 0; i < 200; ++i) {
    const int fd = connectFrom("127.0.0." + std::to_string(2 + i), links());
    if (fd >= 0) slow.push_back(fd);
  }
  // Each sends its request a byte at a time, as slowly as the idle timeout lets it.
  std::thread trickle([&] {
    const std::string bytes = "GET /share/0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: booth.test\r\n";
    for (std::size_t at = 0; !stop && at < bytes.size(); ++at) {
      for (int fd : slow) ::send(fd, &bytes[at], 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  std::atomic<std::uint64_t> uploaded = 0;
  std::thread upload([&] {
    const int fd = connectFrom("127.0.0.250", links());
    if (fd < 0) return;
    const std::string head =
        "POST /share/0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: booth.test\r\nTransfer-Encoding: "
        "chunked\r\n\r\n";
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    const std::string chunk = "10000\r\n" + std::string(0x10000, 'x') + "\r\n";
    while (!stop && uploaded < (1ull << 30)) {
      const ssize_t n = ::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL);
      if (n <= 0) break;  // refused and closed: the upload is over
      uploaded += std::uint64_t(n);
    }
    ::close(fd);
  });

  httplib::Client kioskClient("127.0.0.1", kiosk());
  std::vector<double> milliseconds;
  for (int i = 0; i < 100; ++i) {
    const auto started = Clock::now();
    auto status = kioskClient.Get("/api/v1/status");
    milliseconds.push_back(std::chrono::duration<double, std::milli>(Clock::now() - started).count());
    ASSERT_TRUE(status) << "the kiosk's status did not answer";
    EXPECT_EQ(status->status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop = true;
  trickle.join();
  upload.join();
  for (int fd : slow) ::close(fd);
  const std::size_t residentAfter = residentKilobytes(daemon_->pid());

  std::ranges::sort(milliseconds);
  const double p50 = milliseconds[50], p99 = milliseconds[98], worst = milliseconds.back();
  std::printf("kiosk status under attack: p50 %.1f ms, p99 %.1f ms, max %.1f ms (target: within 50 ms)%s\n", p50, p99,
              worst, worst > 50 ? "  MISS" : "");
  std::printf(
      "upload sent before the listener closed it: %.1f MB of 1024; %zu of 200 slow connections made; "
      "resident memory %zu -> %zu kB\n",
      double(uploaded) / 1e6, slow.size(), residentBefore, residentAfter);
  // Not a timing assertion: the stall this guards against (the old server) was 15 s.
  EXPECT_LT(worst, 5000.0) << "the kiosk stalled";
  EXPECT_LT(uploaded.load(), 64ull << 20) << "the upload was read instead of refused";
  EXPECT_LT(residentAfter, residentBefore + 64 * 1024) << "memory grew with the attack";
  expectStillServing();
}

}  // namespace
}  // namespace scanstation::test
