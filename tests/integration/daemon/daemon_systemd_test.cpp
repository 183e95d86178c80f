// scanstationd as systemd sees it: READY=1 once it listens, WATCHDOG=1 while it runs, STOPPING=1
// on SIGTERM, each a datagram on $NOTIFY_SOCKET, which this test plays.

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "daemon_fixture.hpp"

namespace scanstation::test {
namespace {

// The socket systemd would listen on for the service's notifications.
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    // A safety net against a stuck test only: a notification that never comes fails it.
    timeval wait{60, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  }
  ~NotifySocket() { ::close(fd_); }
  bool bound() const { return bound_; }
  // The next datagram, or "" when none came.
  std::string next() {
    char buffer[512];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    return n > 0 ? std::string(buffer, std::size_t(n)) : "";
  }
  // Datagrams until one starts with `prefix`; that one, or "" when none came.
  std::string until(const std::string& prefix) {
    for (std::string message = next(); !message.empty(); message = next())
      if (message.starts_with(prefix)) return message;
    return "";
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST_F(DaemonTest, TellsSystemdItIsReadyPingsTheWatchdogAndSaysItStops) {
  NotifySocket systemd(temp_.path() / "notify");
  ASSERT_TRUE(systemd.bound());
  DaemonSettings s = settings();
  s.environment = {{"NOTIFY_SOCKET", (temp_.path() / "notify").string()}, {"WATCHDOG_USEC", "400000"}};
  auto daemon = start(s);
  ASSERT_TRUE(daemon->running()) << daemon->log();
  const std::string ready = systemd.until("READY=1");
  EXPECT_NE(ready.find("STATUS=listening on http://127.0.0.1:" + std::to_string(daemon->port())), std::string::npos)
      << ready;
  EXPECT_EQ(systemd.until("WATCHDOG=1"), "WATCHDOG=1");
  EXPECT_EQ(systemd.until("WATCHDOG=1"), "WATCHDOG=1") << "again, from the loop";
  std::thread stopper([&] { EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log(); });
  EXPECT_EQ(systemd.until("STOPPING=1"), "STOPPING=1");
  stopper.join();
}

}  // namespace
}  // namespace scanstation::test
