#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>

#include "scanstation/drivers/v4l2/v4l2_io.hpp"

namespace scanstation {
namespace {

class SystemV4l2Io final : public V4l2Io {
 public:
  SysResult<int> open(const std::string& path) override {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return std::unexpected(errno);
    return fd;
  }

  void close(int fd) override { ::close(fd); }

  SysResult<int> ioctl(int fd, unsigned long request, void* argument) override {
    int result = 0;
    do result = ::ioctl(fd, request, argument);
    while (result < 0 && errno == EINTR);
    if (result < 0) return std::unexpected(errno);
    return result;
  }

  SysResult<void*> mmap(int fd, std::size_t length, std::int64_t offset) override {
    void* address = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, static_cast<off_t>(offset));
    if (address == MAP_FAILED) return std::unexpected(errno);
    return address;
  }

  void munmap(void* address, std::size_t length) override { ::munmap(address, length); }

  SysResult<short> poll(int fd, short events, Microseconds timeout) override {
    pollfd entry{fd, events, 0};
    // Rounded up, so that a wait never ends before its deadline.
    const int milliseconds = static_cast<int>((timeout.count() + 999) / 1000);
    const int result = ::poll(&entry, 1, milliseconds);
    if (result < 0) return std::unexpected(errno);
    return result == 0 ? short{0} : entry.revents;
  }

  std::vector<std::string> listDirectory(const std::string& path) override {
    std::vector<std::string> names;
    DIR* directory = ::opendir(path.c_str());
    if (directory == nullptr) return names;
    while (const dirent* entry = ::readdir(directory)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(directory);
    return names;
  }

  SysResult<std::string> realPath(const std::string& path) override {
    char resolved[PATH_MAX];
    if (::realpath(path.c_str(), resolved) == nullptr) return std::unexpected(errno);
    return std::string(resolved);
  }

  Clock& clock() override { return clock_; }

 private:
  SteadyClock clock_;
};

}  // namespace

std::shared_ptr<V4l2Io> systemV4l2Io() {
  static const std::shared_ptr<V4l2Io> io = std::make_shared<SystemV4l2Io>();
  return io;
}

}  // namespace scanstation
