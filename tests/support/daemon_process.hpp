#pragma once
// The real scanstationd, started by a test or a benchmark as a station would start it: its own
// config and data folder, a free loopback port, and readiness taken from the "listening on"
// line it prints, never from a sleep. Plus a client of its event stream.

#include <httplib.h>
#include <sys/types.h>

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace scanstation::test {

inline constexpr const char* kOperatorToken = "operator-token-for-the-tests";

struct DaemonSettings {
  std::filesystem::path dataFolder;
  std::string rigBackend;           // sim:RECORDING[?faults]
  int retentionSeconds = 86400;
  std::size_t maxRequestBytes = 4096;
  std::string listenHost = "127.0.0.1";
  bool apiFromNetwork = false;
  std::string shareHost;  // [downloads] share_host; empty: download links off
  int shareLinkSeconds = 0;  // [downloads] link_seconds; 0: the daemon's default
  std::vector<std::string> extraArguments;
  std::vector<std::pair<std::string, std::string>> environment;  // set for the daemon alone
};

// The config file's text for these settings (listening on port 0 of listenHost).
std::string daemonConfig(const DaemonSettings& settings);

class DaemonProcess {
 public:
  // Writes the config beside the data folder and starts the daemon; running() is false when it
  // did not come up (log() says why).
  explicit DaemonProcess(const DaemonSettings& settings);
  ~DaemonProcess();  // SIGKILL if still running
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  bool running() const { return pid_ > 0; }
  int port() const { return port_; }
  httplib::Client client() const;
  // Sends `signal` and waits for the exit; the exit status (128 + signal when killed by one).
  int stop(int signal);
  // What it wrote to stderr so far, for failure messages.
  std::string log() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::filesystem::path logFile_;
};

// Runs `scanstationd ARGUMENTS` to its end: exit status and stderr.
struct ExitResult {
  int status = -1;
  std::string stderrText;
};
ExitResult runDaemonToExit(const std::vector<std::string>& arguments);

struct ReceivedEvent {
  std::string type;
  nlohmann::json data;
};

// A client of GET /api/v1/events on a thread of its own; the constructor returns once the
// stream is open (its "hello" has come) or could not be opened.
class EventStream {
 public:
  explicit EventStream(int port);
  ~EventStream();
  bool open() const;

  // The first event (of those received since the stream opened) that `matches`; waits for it.
  // Empty only if the stream ends first or nothing comes for minutes (the test is stuck).
  std::optional<ReceivedEvent> waitFor(const std::function<bool(const ReceivedEvent&)>& matches);
  // The state-changing "scan" event of scan `id` that reaches one of the final states.
  std::optional<ReceivedEvent> waitForScanEnd(const std::string& id);
  std::vector<ReceivedEvent> received() const;

 private:
  void parse(std::string_view chunk);

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<ReceivedEvent> events_;
  std::string pending_;
  bool open_ = false, ended_ = false, stop_ = false;
  std::thread thread_;
};

httplib::Headers authorization(const std::string& token);

}  // namespace scanstation::test
