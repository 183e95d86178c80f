// scanstationd: the scan station's daemon. Its lifecycle, in order: validated config ->
// logging -> store (settling what a crash interrupted) -> rig -> scan service -> garments -> HTTP ->
// READY -> the loop (signals, watchdog, retention) -> teardown in reverse.
//
// Signals are blocked in every thread and taken by the loop alone (sigtimedwait): SIGTERM or
// SIGINT stops the daemon cleanly; a second one while it stops forces the exit.

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>

#include "scanstation/common/files.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/pipeline/rig_address.hpp"
#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/server/config.hpp"
#include "scanstation/server/credentials.hpp"
#include "scanstation/server/event_bus.hpp"
#include "scanstation/server/http_api.hpp"
#include "scanstation/server/scan_service.hpp"
#include "scanstation/server/store.hpp"
#include "scanstation/server/systemd.hpp"

namespace {

using namespace scanstation;
using namespace scanstation::server;
using namespace std::chrono_literals;

// The kiosk asks its status several times a second; an answer slower than this is a stall.
constexpr auto kHttpAnswerLimit = 2000ms;

int exitWithError(std::string_view message) {
  std::fprintf(stderr, "scanstationd: %.*s\n", int(message.size()), message.data());
  return 1;
}

sigset_t stopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  return signals;
}

// The signal that arrived within `timeout`, or 0.
int waitForSignal(const sigset_t& signals, std::chrono::milliseconds timeout) {
  const timespec wait{time_t(timeout.count() / 1000), long(timeout.count() % 1000) * 1'000'000};
  const int signal = sigtimedwait(&signals, nullptr, &wait);
  return signal > 0 ? signal : 0;
}

// The rig of the config, checked against the rig definition the config names, if any.
Result<std::unique_ptr<Rig>> openRig(const DaemonConfig& config) {
  const auto clock = std::make_shared<SteadyClock>();
  auto rig = createRig(config.rigBackend, clock);
  if (!rig) return fail(rig.error().context("rig.backend"));
  if (config.rigDefinition) {
    auto definition = loadRigToml(*config.rigDefinition);
    if (!definition) return fail(definition.error().context("rig.definition"));
    if (definition->name != (*rig)->definition().name)
      return fail(ErrorCode::InvalidInput, "rig.definition: " + config.rigDefinition->string() + " is rig '" +
                                               definition->name + "', but " + config.rigBackend + " is rig '" +
                                               (*rig)->definition().name + "'");
  }
  return rig;
}

// The download links' TLS identity, where the listener speaks TLS itself: the certificate from its
// file, the key from the credential "tls-key" (or its file of mode 0600).
Result<std::optional<TlsIdentity>> loadTls(const DownloadsConfig& downloads) {
  if (!downloads.tlsCertificate) return std::optional<TlsIdentity>();
  auto certificate = readFile(*downloads.tlsCertificate);
  if (!certificate) return fail(certificate.error().context("downloads.tls_certificate"));
  auto key = loadCredential("tls-key", downloads.tlsKey);
  if (!key) return fail(key.error().context("downloads.tls_key"));
  return std::optional<TlsIdentity>(TlsIdentity{std::move(*certificate), std::move(*key)});
}

// The station key, decoded into locked memory: the one plain copy on the way (the parser's) is
// wiped at once.
Result<SecretKey> loadStationSecretKey(const std::optional<std::filesystem::path>& fallback) {
  return SecretKey::filledBy([&](std::span<std::byte, SecretKey::kSize> out) -> Status {
    auto key = loadStationKey(fallback);
    if (!key) return fail(key.error());
    std::memcpy(out.data(), key->data(), out.size());
    ::explicit_bzero(key->data(), key->size());
    return {};
  });
}

// The store with the station's key, its work in RAM ([store] work, or the default).
Result<std::unique_ptr<Store>> openStore(const DaemonConfig& config) {
  auto stationKey = loadStationSecretKey(config.stationKeyFile);
  if (!stationKey) return fail(stationKey.error().context("store.station_key_file"));
  return Store::open(config.dataFolder, {std::move(*stationKey), config.workFolder.value_or(defaultWorkRoot())});
}

// Every `interval`: the moment has come (and the next is set).
class Every {
 public:
  explicit Every(std::chrono::steady_clock::duration interval) : interval_(interval), next_(now() + interval) {}
  bool due() {
    if (now() < next_) return false;
    next_ = now() + interval_;
    return true;
  }

 private:
  static std::chrono::steady_clock::time_point now() { return std::chrono::steady_clock::now(); }
  std::chrono::steady_clock::duration interval_;
  std::chrono::steady_clock::time_point next_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"scanstationd: the scan station's daemon (HTTP API, events and UI; the rig; the store)"};
  std::filesystem::path configFile = "config/scanstation.toml";
  ConfigOverrides overrides;
  app.add_option("--config", configFile, "configuration (TOML; every key is documented in config/scanstation.toml)");
  app.add_option("--listen", overrides.listen,
                 "HOST:PORT to listen on, overriding server.listen (port 0: any free port)");
  app.add_option("--data", overrides.dataFolder, "data folder, overriding store.data");
  app.add_option("--rig", overrides.rigBackend,
                 "rig backend, overriding rig.backend: sim:RECORDING[?faults] or hardware:STATION_WIRING");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  // Nothing the daemon creates is anyone else's to read: biometric data (the unit sets it too).
  ::umask(0077);
  // Before any thread starts, so that every thread inherits the mask and only the loop sees them.
  const sigset_t signals = stopSignals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a client that hangs up is an error on its socket, not the end of us

  auto config = loadConfig(configFile, overrides);
  if (!config) return exitWithError(config.error().message);
  if (loggingToJournal()) useJournalForLogs();
  spdlog::set_level(spdlog::level::from_str(config->logLevel));
  auto log = logger("daemon");

  auto operatorToken = loadOperatorToken(config->operatorTokenFile);
  if (!operatorToken) return exitWithError(operatorToken.error().context("access.operator_token_file").message);
  auto tls = loadTls(config->downloads);
  if (!tls) return exitWithError(tls.error().message);

  auto store = openStore(*config);
  if (!store) return exitWithError(store.error().message);
  const RecoveryReport& recovery = (*store)->recovery();
  if (recovery.interruptedScans + recovery.removedLeftovers + recovery.sealedPlainFiles > 0)
    log->warn("store {}: {} interrupted scans marked failed, {} leftovers removed, {} files kept in plain sealed",
              config->dataFolder.string(), recovery.interruptedScans, recovery.removedLeftovers,
              recovery.sealedPlainFiles);

  auto rig = openRig(*config);
  if (!rig) return exitWithError(rig.error().message);
  EventBus events;
  GarmentService garments(**store, events);
  auto scans =
      ScanService::create(**store, events, garments, std::move(*rig),
                          {config->rigBackend, config->frameTimeout, config->retention, config->fieldRecordings});
  if (!scans) return exitWithError(scans.error().message);

  auto http = HttpApi::start({config->listen, config->maxRequestBytes, config->uiFolder, std::move(*operatorToken),
                              config->downloads, std::move(*tls)},
                             **scans, garments, **store, events);
  if (!http) return exitWithError(http.error().message);
  const std::string host = config->listen.host.find(':') != std::string::npos && !config->listen.host.starts_with('[')
                               ? "[" + config->listen.host + "]"
                               : config->listen.host;
  const std::string address = "http://" + host + ":" + std::to_string((*http)->port());
  // On stdout, flushed: what a script (or a test) waits for before it connects.
  std::printf("listening on %s\n", address.c_str());
  if (const auto links = (*http)->downloadsPort())
    std::printf("download links at %s (listening on %s:%d)\n", config->downloads.publicUrl.c_str(),
                config->downloads.listen->host.c_str(), *links);
  std::fflush(stdout);
  log->info("listening on {}, rig {}, data {} (sealed), work {} (RAM)", address, config->rigBackend,
            config->dataFolder.string(), (*store)->workPath().string());
  notifyReady("listening on " + address);

  // The loop: a signal, or every tick the watchdog and the retention sweep.
  const auto watchdog = watchdogInterval();
  const auto tick = std::min<std::chrono::milliseconds>(
      1000ms, watchdog ? std::chrono::duration_cast<std::chrono::milliseconds>(*watchdog / 2) : 1000ms);
  Every sweep(std::clamp<std::chrono::steady_clock::duration>(config->retention / 2, 1s, 60s));
  int signal = 0;
  while ((signal = waitForSignal(signals, tick)) == 0) {
    // Only while the worker makes progress and the kiosk's listener answers: a stuck stage or a
    // stalled HTTP side lets systemd restart us.
    if (watchdog && (*scans)->healthy() && (*http)->answers(kHttpAnswerLimit)) notifyWatchdog();
    if (sweep.due()) {
      if (auto removed = (*scans)->removeExpired(); !removed) log->error("retention: {}", removed.error().message);
      if (auto pruned = (*store)->pruneAudit(config->auditRetention); !pruned)
        log->error("audit retention: {}", pruned.error().message);
    }
  }

  log->info("signal {}: stopping", signal);
  notifyStopping();
  events.close();  // ends the event streams, which would hold the HTTP threads
  (*http)->stop();
  (*scans)->requestStop();
  while (!(*scans)->waitStopped(100ms))
    if (waitForSignal(signals, 0ms) != 0) {
      log->warn("second signal: exiting without waiting for the scan");
      std::_Exit(1);
    }
  scans->reset();
  store->reset();
  log->info("stopped");
  return 0;
}
