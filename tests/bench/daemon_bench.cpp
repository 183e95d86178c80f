// scanstationd under load while it processes a scan: 50 clients poll GET /api/v1/status and 5
// fetch a body.glb, each on its own keep-alive connection, from loopback. Reports requests per
// second, the status requests' latency (p50, p99, max) and how much longer the scan takes
// under that load than alone. Targets (issue 7): status p99 under 20 ms; the scan's time grows
// by less than 25 %.
//
// Two loads: back to back (each client sends its next request as soon as the last is answered:
// an overload, which on a small machine takes the cores from the scan), and paced as kiosks and
// viewers are (status every 100 ms, a glb every second per client).
//
// Usage: scanstation_daemon_bench [RIG_BACKEND] (default: the test rig's recording of the
// daemon tests; e.g. sim:build/demo/synthesised for the station's own rig).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <thread>
#include <vector>

#include "daemon_process.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr std::size_t kStatusClients = 50, kGlbClients = 5;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// POST a scan and wait for its end on the event stream; the time from the POST to "ready".
struct TimedScan {
  std::string id;
  double ms = 0;
  bool ready = false;
};
TimedScan timeOneScan(const test::DaemonProcess& daemon, test::EventStream& events) {
  TimedScan scan;
  const auto start = Clock::now();
  auto response = daemon.client().Post("/api/v1/operator/test-scan", test::authorization(test::kOperatorToken), "",
                                       "application/json");
  if (!response || response->status != 202) return scan;
  scan.id = nlohmann::json::parse(response->body)["scan"]["id"];
  const auto end = events.waitForScanEnd(scan.id);
  scan.ms = millisecondsSince(start);
  scan.ready = end && end->data["state"] == "ready";
  return scan;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, std::size_t(p * double(values.size())))];
}

struct Load {
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> glbFetches{0}, failures{0};
  std::vector<std::vector<double>> statusLatencies = std::vector<std::vector<double>>(kStatusClients);
  std::vector<std::thread> threads;

  // One client on its own keep-alive connection, sending `request` every `every` (0: back to
  // back); `request` says whether it got its answer.
  void addClient(int port, std::chrono::milliseconds every, std::function<bool(httplib::Client&)> request) {
    threads.emplace_back([this, port, every, request] {
      httplib::Client client("127.0.0.1", port);
      client.set_keep_alive(true);
      for (auto next = Clock::now(); !stop; next += every) {
        std::this_thread::sleep_until(next);
        if (!request(client)) ++failures;
      }
    });
  }

  void start(int port, const std::string& glbPath, std::chrono::milliseconds statusEvery,
             std::chrono::milliseconds glbEvery) {
    for (std::size_t c = 0; c < kStatusClients; ++c)
      addClient(port, statusEvery, [this, c](httplib::Client& client) {
        const auto sent = Clock::now();
        auto response = client.Get("/api/v1/status");
        if (!response || response->status != 200) return false;
        statusLatencies[c].push_back(millisecondsSince(sent));
        return true;
      });
    for (std::size_t c = 0; c < kGlbClients; ++c)
      addClient(port, glbEvery, [this, glbPath](httplib::Client& client) {
        auto response = client.Get(glbPath, test::authorization(test::kOperatorToken));
        if (!response || response->status != 200) return false;
        ++glbFetches;
        return true;
      });
  }
  void finish() {
    stop = true;
    for (auto& t : threads) t.join();
  }
};

void measureUnderLoad(const test::DaemonProcess& daemon, test::EventStream& events, const std::string& glbScan,
                      double aloneMs, const char* name, std::chrono::milliseconds statusEvery,
                      std::chrono::milliseconds glbEvery) {
  Load load;
  const auto loadStart = Clock::now();
  load.start(daemon.port(), "/api/v1/scans/" + glbScan + "/body.glb", statusEvery, glbEvery);
  const TimedScan loaded = timeOneScan(daemon, events);
  load.finish();
  const double seconds = millisecondsSince(loadStart) / 1000;

  std::vector<double> latencies;
  for (const auto& perClient : load.statusLatencies) latencies.insert(latencies.end(), perClient.begin(), perClient.end());
  std::printf("-- %zu clients on status, %zu on glb, %s\n", kStatusClients, kGlbClients, name);
  std::printf("scan under load     %8.0f ms  (%+.0f %%; target < +25 %%)%s\n", loaded.ms, 100 * (loaded.ms / aloneMs - 1),
              loaded.ready ? "" : "  -- did not get ready");
  std::printf("status requests     %8zu  (%.0f /s)\n", latencies.size(), double(latencies.size()) / seconds);
  std::printf("status latency      p50 %.2f ms, p99 %.2f ms (target < 20 ms), max %.2f ms\n", percentile(latencies, 0.5),
              percentile(latencies, 0.99), percentile(latencies, 1.0));
  std::printf("glb fetches         %8zu  (%.1f /s)\n", load.glbFetches.load(), double(load.glbFetches) / seconds);
  std::printf("failed requests     %8zu\n", load.failures.load());
}

int run(const std::string& backend) {
  const fs::path root = fs::temp_directory_path() / ("scanstation-daemon-bench-" + std::to_string(::getpid()));
  fs::create_directories(root);
  test::DaemonSettings settings;
  settings.dataFolder = root / "data";
  settings.rigBackend = backend;
  test::DaemonProcess daemon(settings);
  if (!daemon.running()) {
    std::fprintf(stderr, "scanstationd did not start: %s\n", daemon.log().c_str());
    return 1;
  }
  test::EventStream events(daemon.port());
  // The first scan warms the processor's buffers (a station's second scan is its fast one)
  // and gives the glb that the load fetches; the second is the baseline, alone.
  const TimedScan warm = timeOneScan(daemon, events);
  const TimedScan alone = timeOneScan(daemon, events);
  if (!warm.ready || !alone.ready) {
    std::fprintf(stderr, "a scan did not get ready: %s\n", daemon.log().c_str());
    return 1;
  }
  std::printf("rig %s, %u cores\n", backend.c_str(), std::thread::hardware_concurrency());
  std::printf("scan alone          %8.0f ms\n", alone.ms);
  using std::chrono::milliseconds;
  measureUnderLoad(daemon, events, warm.id, alone.ms, "back to back", milliseconds(0), milliseconds(0));
  measureUnderLoad(daemon, events, warm.id, alone.ms, "paced: status every 100 ms, glb every 1 s", milliseconds(100),
                   milliseconds(1000));
  daemon.stop(SIGTERM);
  fs::remove_all(root);
  return 0;
}

}  // namespace
}  // namespace scanstation

int main(int argc, char** argv) {
  return scanstation::run(argc > 1 ? argv[1] : std::string("sim:") + SCANSTATION_DAEMON_RECORDING);
}
