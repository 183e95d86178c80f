#include "daemon_process.hpp"

#include <sqlite3.h>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "scanstation/common/files.hpp"
#include "scanstation/server/credentials.hpp"
#include "scanstation/server/scan_vault.hpp"

namespace scanstation::test {
namespace {

namespace fs = std::filesystem;
// Only a safety net against a stuck test: nothing is asserted on how long anything takes.
constexpr auto kStuck = std::chrono::minutes(5);

std::vector<char*> argv(std::vector<std::string>& arguments) {
  std::vector<char*> pointers;
  for (std::string& a : arguments) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  return pointers;
}

using Environment = std::vector<std::pair<std::string, std::string>>;

// Forks and execs the daemon with stdout to `stdoutFd` (if not -1) and stderr to `log`.
pid_t spawn(std::vector<std::string> arguments, int stdoutFd, const fs::path& log,
            const Environment& environment = {}) {
  arguments.insert(arguments.begin(), SCANSTATIOND);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // A test that dies (an assertion that aborts, a sanitizer) takes its daemon with it.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    for (const auto& [name, value] : environment) ::setenv(name.c_str(), value.c_str(), 1);
    if (stdoutFd >= 0) ::dup2(stdoutFd, STDOUT_FILENO);
    std::FILE* err = std::fopen(log.c_str(), "w");
    if (err != nullptr) ::dup2(::fileno(err), STDERR_FILENO);
    auto pointers = argv(arguments);
    ::execv(pointers[0], pointers.data());
    ::_exit(127);
  }
  return pid;
}

int exitStatus(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string readAll(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

namespace {

// The station key of the test daemons (kStationKey), as a daemon loads it.
Result<server::SecretKey> testStationKey() {
  return server::SecretKey::filledBy([](std::span<std::byte, server::SecretKey::kSize> out) -> Status {
    auto key = server::parseStationKey(kStationKey);
    if (!key) return fail(key.error());
    std::memcpy(out.data(), key->data(), out.size());
    return {};
  });
}

// The scan's key from its row, unwrapped with the test daemons' station key.
Result<server::SecretKey> scanKeyOf(const fs::path& dataFolder, const std::string& scanId) {
  auto station = testStationKey();
  if (!station) return fail(station.error());
  sqlite3* db = nullptr;
  if (sqlite3_open_v2((dataFolder / "scans.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return fail(ErrorCode::Io, (dataFolder / "scans.db").string() + ": cannot open");
  }
  sqlite3_stmt* select = nullptr;
  std::vector<std::byte> wrapped;
  if (sqlite3_prepare_v2(db, "SELECT wrapped_key FROM scans WHERE id = ?", -1, &select, nullptr) == SQLITE_OK &&
      sqlite3_bind_text(select, 1, scanId.c_str(), -1, SQLITE_TRANSIENT) == SQLITE_OK &&
      sqlite3_step(select) == SQLITE_ROW) {
    const auto* p = static_cast<const std::byte*>(sqlite3_column_blob(select, 0));
    if (p) wrapped.assign(p, p + sqlite3_column_bytes(select, 0));
  }
  sqlite3_finalize(select);
  sqlite3_close(db);
  if (wrapped.empty()) return fail(ErrorCode::NotFound, "scans.db: no key of scan " + scanId);
  return server::unwrapScanKey(*station, wrapped, scanId);
}

}  // namespace

Status openSealedFolder(const fs::path& dataFolder, const std::string& scanId, const fs::path& relative,
                        const fs::path& into) {
  auto key = scanKeyOf(dataFolder, scanId);
  if (!key) return fail(key.error());
  const fs::path root = dataFolder / "scans" / scanId / relative;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const fs::path inside = it->path().lexically_relative(root);
    auto context = server::fileContext(scanId, relative / inside);
    if (!context) return fail(context.error());
    auto plain = server::openFile(it->path(), *key, *context);
    if (!plain) return fail(plain.error());
    fs::create_directories((into / inside).parent_path());
    if (Status s = writeFile(into / inside, *plain); !s) return s;
  }
  if (ec) return fail(ErrorCode::Io, root.string() + ": cannot list: " + ec.message());
  return {};
}

std::string daemonConfig(const DaemonSettings& s) {
  std::string downloads;
  if (!s.downloadsListen.empty()) {
    downloads = "[downloads]\nlisten = \"" + s.downloadsListen + "\"\npublic_url = \"" + s.publicUrl + "\"\n";
    if (!s.tlsCertificate.empty())
      downloads += "tls_certificate = \"" + s.tlsCertificate.string() + "\"\ntls_key = \"" + s.tlsKey.string() + "\"\n";
    if (s.shareLinkSeconds) downloads += "link_seconds = " + std::to_string(s.shareLinkSeconds) + "\n";
  }
  return "[server]\nlisten = \"" + s.listenHost + ":0\"\nmax_request_bytes = " + std::to_string(s.maxRequestBytes) +
         "\nui = \"" + (s.uiFolder.empty() ? std::string(SCANSTATION_SOURCE_DIR "/ui") : s.uiFolder.string()) +
         "\"\n"
         "[store]\ndata = \"" +
         s.dataFolder.string() + "\"\nretention_seconds = " + std::to_string(s.retentionSeconds) +
         "\nstation_key_file = \"" + s.dataFolder.string() + ".station-key\"\n" +
         (s.workRoot.empty() ? std::string() : "work = \"" + s.workRoot.string() + "\"\n") + "[rig]\nbackend = \"" +
         s.rigBackend + "\"\n[access]\noperator_token_file = \"" + s.dataFolder.string() + ".token\"\n" + downloads +
         "[log]\nlevel = \"info\"\n";
}

void writeDaemonSecrets(const DaemonSettings& settings, const std::string& token) {
  const fs::path file = settings.dataFolder.string() + ".token";
  std::ofstream(file) << token << "\n";
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  // The station key, once: a data folder's scans open only with the key they were sealed with.
  const fs::path key = settings.dataFolder.string() + ".station-key";
  if (fs::exists(key)) return;
  std::ofstream(key) << kStationKey << "\n";
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
}

DaemonProcess::DaemonProcess(const DaemonSettings& settings) {
  const fs::path config = settings.dataFolder.string() + ".toml";
  logFile_ = settings.dataFolder.string() + ".log";
  std::ofstream(config) << daemonConfig(settings);
  writeDaemonSecrets(settings);
  std::vector<std::string> arguments = {"--config", config.string()};
  arguments.insert(arguments.end(), settings.extraArguments.begin(), settings.extraArguments.end());
  int pipeFds[2];
  if (::pipe(pipeFds) != 0) return;
  pid_ = spawn(arguments, pipeFds[1], logFile_, settings.environment);
  ::close(pipeFds[1]);
  // Readiness: the line the daemon prints once its socket is bound.
  std::FILE* out = ::fdopen(pipeFds[0], "r");
  char line[256];
  const std::string prefix = "listening on http://" + settings.listenHost + ":";
  const std::string linksPrefix = "download links at ";
  while (std::fgets(line, sizeof line, out) != nullptr) {
    const std::string text = line;
    if (text.starts_with(prefix)) port_ = std::stoi(text.substr(prefix.size()));
    // "download links at URL (listening on HOST:PORT)", printed right after.
    if (text.starts_with(linksPrefix)) downloadsPort_ = std::stoi(text.substr(text.rfind(':') + 1));
    if (port_ != 0 && (settings.downloadsListen.empty() || downloadsPort_ != 0)) break;
  }
  std::fclose(out);  // the daemon prints nothing more on stdout
  if (port_ == 0) {
    exitStatus(pid_);  // it ended without listening; log() says why
    pid_ = -1;
  }
}

DaemonProcess::~DaemonProcess() {
  if (running()) stop(SIGKILL);
}

httplib::Client DaemonProcess::client() const {
  httplib::Client client("127.0.0.1", port_);
  client.set_read_timeout(std::chrono::seconds(60));
  return client;
}

int DaemonProcess::stop(int signal) {
  if (!running()) return -1;
  ::kill(pid_, signal);
  const int status = exitStatus(pid_);
  pid_ = -1;
  return status;
}

std::string DaemonProcess::log() const { return readAll(logFile_); }

ExitResult runDaemonToExit(const std::vector<std::string>& arguments) {
  const fs::path log = fs::temp_directory_path() / ("scanstationd-exit-" + std::to_string(::getpid()) + ".log");
  const pid_t pid = spawn(arguments, -1, log);
  ExitResult result{exitStatus(pid), readAll(log)};
  fs::remove(log);
  return result;
}

EventStream::EventStream(int port, std::string path, std::string token) {
  thread_ = std::thread([this, port, path = std::move(path), token = std::move(token)] {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(std::chrono::seconds(30));
    client.Get(path, token.empty() ? httplib::Headers{} : authorization(token),
               [this](const char* data, std::size_t length) {
                 std::lock_guard lock(mutex_);
                 parse(std::string_view(data, length));
                 changed_.notify_all();
                 return !stop_;
               });
    std::lock_guard lock(mutex_);
    ended_ = true;
    changed_.notify_all();
  });
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, kStuck, [&] { return open_ || ended_; });
}

bool EventStream::open() const {
  std::lock_guard lock(mutex_);
  return open_;
}

EventStream::~EventStream() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  thread_.join();  // the daemon's ping, at least every second, lets the receiver see stop_
}

void EventStream::parse(std::string_view chunk) {
  pending_ += chunk;
  std::size_t end;
  while ((end = pending_.find("\n\n")) != std::string::npos) {
    const std::string block = pending_.substr(0, end);
    pending_.erase(0, end + 2);
    ReceivedEvent event;
    std::string data;
    std::istringstream lines(block);
    for (std::string line; std::getline(lines, line);) {
      if (line.starts_with("event: ")) event.type = line.substr(7);
      if (line.starts_with("data: ")) data = line.substr(6);
    }
    if (event.type.empty()) continue;  // a comment (ping) or the retry line
    if (event.type == "hello") {
      open_ = true;
      continue;
    }
    event.data = nlohmann::json::parse(data, nullptr, false);
    events_.push_back(std::move(event));
  }
}

std::optional<ReceivedEvent> EventStream::waitFor(const std::function<bool(const ReceivedEvent&)>& matches) {
  std::unique_lock lock(mutex_);
  std::optional<ReceivedEvent> found;
  changed_.wait_for(lock, kStuck, [&] {
    for (const ReceivedEvent& e : events_)
      if (matches(e)) {
        found = e;
        return true;
      }
    return ended_;
  });
  return found;
}

std::optional<ReceivedEvent> EventStream::waitForScanEnd(const std::string& id) {
  return waitFor([&](const ReceivedEvent& e) {
    if (e.type != "scan" || e.data.value("id", "") != id) return false;
    const std::string state = e.data.value("state", "");
    return state == "ready" || state == "failed" || state == "deleted";
  });
}

std::vector<ReceivedEvent> EventStream::received() const {
  std::lock_guard lock(mutex_);
  return events_;
}

httplib::Headers authorization(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

}  // namespace scanstation::test
