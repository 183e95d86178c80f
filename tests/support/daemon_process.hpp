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

#include "scanstation/common/error.hpp"

namespace scanstation::test {

// As a station's would be: 40 random characters (the daemon refuses short or shipped tokens).
inline constexpr const char* kOperatorToken = "Tq7vXw2LmZ9kRb4NcY8sJd5HfA3gPe6uVt1oWi0B";

// The station key of test daemons (base64 of 32 bytes, as `head -c 32 /dev/urandom | base64` writes one).
inline constexpr const char* kStationKey = "qL3V8ZtN0xkYp2Wd5HcJr7MfBs9Ga1Eo4Ui6Tn8Ry0A=";

struct DaemonSettings {
  std::filesystem::path dataFolder;
  std::string rigBackend;  // sim:RECORDING[?faults]
  int retentionSeconds = 86400;
  std::filesystem::path workRoot;  // [store] work (on tmpfs); empty: the daemon's default
  std::size_t maxRequestBytes = 4096;
  std::string listenHost = "127.0.0.1";
  std::filesystem::path uiFolder;  // empty: the repository's ui/
  // [downloads]: listen (e.g. "127.0.0.1:0"; empty: download links off), public_url, TLS files
  // (none: plain HTTP behind the HTTPS proxy public_url names), link_seconds (0: the default).
  std::string downloadsListen;
  std::string publicUrl = "https://booth.test";
  std::filesystem::path tlsCertificate, tlsKey;
  int shareLinkSeconds = 0;
  std::vector<std::string> extraArguments;
  std::vector<std::pair<std::string, std::string>> environment;  // set for the daemon alone
};

// The config file's text for these settings (listening on port 0 of listenHost).
std::string daemonConfig(const DaemonSettings& settings);
// The daemon's secrets as a station keeps them outside systemd, each in the file the config names,
// mode 0600: the operator's token, and (unless there already) the station key, kStationKey.
void writeDaemonSecrets(const DaemonSettings& settings, const std::string& token = kOperatorToken);

// A scan's sealed folder `relative` (e.g. "body") under a test daemon's data folder, opened into
// `into` (which exists) as that daemon would open it with kStationKey: for tests that read what
// it keeps.
Status openSealedFolder(const std::filesystem::path& dataFolder, const std::string& scanId,
                        const std::filesystem::path& relative, const std::filesystem::path& into);

class DaemonProcess {
 public:
  // Writes the config beside the data folder and starts the daemon; running() is false when it
  // did not come up (log() says why).
  explicit DaemonProcess(const DaemonSettings& settings);
  ~DaemonProcess();  // SIGKILL if still running
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  int downloadsPort() const { return downloadsPort_; }  // 0 when download links are off
  httplib::Client client() const;
  // Sends `signal` and waits for the exit; the exit status (128 + signal when killed by one).
  int stop(int signal);
  // What it wrote to stderr so far, for failure messages.
  std::string log() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int downloadsPort_ = 0;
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

// A client of the operator's event stream (GET /api/v1/operator/events: every scan's events and
// the station's) on a thread of its own; the constructor returns once the stream is open (its
// "hello" has come) or could not be opened. Another stream (a scan's, the public one) by its path
// and token.
class EventStream {
 public:
  explicit EventStream(int port, std::string path = "/api/v1/operator/events", std::string token = kOperatorToken);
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
