#pragma once
// The daemon under systemd (Type=notify): readiness, stopping and watchdog notifications, and
// logs to the journal. Every call is harmless when not run by systemd: nothing is sent.

#include <chrono>
#include <optional>
#include <string_view>

namespace scanstation::server {

// Whether stderr goes to the journal (systemd sets JOURNAL_STREAM for the service).
bool loggingToJournal();
// Sends every logger's lines to the journal, with their priority and category.
void useJournalForLogs();

void notifyReady(std::string_view status);
void notifyStopping();
void notifyWatchdog();
// How often systemd expects WATCHDOG=1 (WatchdogSec=), when it does.
std::optional<std::chrono::microseconds> watchdogInterval();

}  // namespace scanstation::server
