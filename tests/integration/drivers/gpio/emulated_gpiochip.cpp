// The emulated GPIO chip: a umockdev ioctl handler for the v1 GPIO chardev ABI.
//
// How the fds come about (hardware-and-test-facts §3): a line handle must be a new fd whose
// ioctls come back here, so the handler opens a second emulated node of its own, outside
// /dev's "gpiochip*" names (libgpiod opens every one of those as a chip), and umockdev's
// client-connected signal ties that connection to the handle's lines, in the order opened. An
// event fd is one end of a socket pair; the other stays here for the edges.
//
// A program releases lines by closing their fd, which this never hears of directly: a line is
// found free again when its handle's fd no longer is the node opened for it, or when the
// event socket's reader has gone. Both are checked whenever the line is looked at.

#include "emulated_gpiochip.hpp"

#include <fcntl.h>
#include <linux/gpio.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>

namespace scanstation::testing {
namespace {

Microseconds monotonicNow(std::int64_t* nanoseconds) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  if (nanoseconds) *nanoseconds = ns;
  return Microseconds{ns / 1'000};
}

void copyName(char (&to)[GPIO_MAX_NAME_SIZE], const std::string& from) {
  std::memset(to, 0, sizeof(to));
  std::memcpy(to, from.data(), std::min(from.size(), sizeof(to) - 1));
}

// One ioctl argument structure, copied from the client and back when the ioctl completes.
template <typename T>
class IoctlArgument {
 public:
  explicit IoctlArgument(UMockdevIoctlClient* client) {
    GError* error = nullptr;
    data_ = umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(T), &error);
    g_clear_error(&error);
  }
  ~IoctlArgument() {
    if (data_) umockdev_ioctl_data_unref(data_);
  }
  IoctlArgument(const IoctlArgument&) = delete;
  IoctlArgument& operator=(const IoctlArgument&) = delete;
  T* get() const { return data_ ? reinterpret_cast<T*>(data_->data) : nullptr; }

 private:
  UMockdevIoctlData* data_ = nullptr;
};

}  // namespace

struct EmulatedGpioChip::State {
  enum class Use { Free, Input, Output, Events, OtherProgram };

  struct Line {
    std::string name;
    bool high = true;
    Use use = Use::Free;
    std::string consumer;
    int handle = -1;           // Input/Output: the handle's id
    int eventWriter = -1;      // Events: our end of the socket pair
    std::uint32_t eventFlags = 0;
    std::vector<LevelChange> history;
  };

  struct Handle {
    std::vector<unsigned> offsets;
    bool output = false;
    int fd = -1;  // the fd the program holds, and what it was when opened
    dev_t device = 0;
    ino_t inode = 0;
  };

  std::string name, label, path, handlePath;
  mutable std::mutex mutex;
  std::vector<Line> lines;
  std::map<int, Handle> handles;  // by id
  int nextHandle = 0;
  std::deque<int> awaitingConnection;  // handles opened, in order, whose connection is not yet seen
  std::map<UMockdevIoctlClient*, int> handleOfClient;

  Line* find(const std::string& lineName) {
    for (auto& line : lines)
      if (line.name == lineName) return &line;
    return nullptr;
  }

  void release(Line& line) {
    if (line.eventWriter >= 0) close(line.eventWriter);
    line.use = Use::Free;
    line.consumer.clear();
    line.handle = -1;
    line.eventWriter = -1;
    line.eventFlags = 0;
  }

  void dropHandle(int id) {
    for (const unsigned offset : handles.at(id).offsets) release(lines[offset]);
    handles.erase(id);
  }

  // Finds out whether the program still holds the line (see the top of the file).
  void refresh(Line& line) {
    if (line.use == Use::Events) {
      pollfd reader{line.eventWriter, POLLOUT, 0};
      if (poll(&reader, 1, 0) == 1 && (reader.revents & (POLLERR | POLLHUP))) release(line);
    } else if (line.use == Use::Input || line.use == Use::Output) {
      const Handle& handle = handles.at(line.handle);
      struct stat now {};
      if (fstat(handle.fd, &now) != 0 || now.st_dev != handle.device || now.st_ino != handle.inode)
        dropHandle(line.handle);
    }
  }

  std::optional<int> lineAt(std::uint32_t offset) {
    if (offset >= lines.size()) return std::nullopt;
    refresh(lines[offset]);
    return static_cast<int>(offset);
  }

  // Each handler completes the ioctl: the result, or -1 and an errno.
  void chipInfo(UMockdevIoctlClient* client) {
    IoctlArgument<gpiochip_info> info(client);
    if (!info.get()) return umockdev_ioctl_client_complete(client, -1, EFAULT);
    copyName(info.get()->name, name);
    copyName(info.get()->label, label);
    info.get()->lines = static_cast<std::uint32_t>(lines.size());
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  void lineInfo(UMockdevIoctlClient* client) {
    IoctlArgument<gpioline_info> info(client);
    if (!info.get()) return umockdev_ioctl_client_complete(client, -1, EFAULT);
    const auto offset = lineAt(info.get()->line_offset);
    if (!offset) return umockdev_ioctl_client_complete(client, -1, EINVAL);
    const Line& line = lines[*offset];
    info.get()->flags = line.use == Use::Free ? 0 : GPIOLINE_FLAG_KERNEL;
    if (line.use == Use::Output || line.use == Use::OtherProgram) info.get()->flags |= GPIOLINE_FLAG_IS_OUT;
    copyName(info.get()->name, line.name);
    copyName(info.get()->consumer, line.consumer);
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  void lineHandle(UMockdevIoctlClient* client) {
    IoctlArgument<gpiohandle_request> request(client);
    auto* req = request.get();
    if (!req) return umockdev_ioctl_client_complete(client, -1, EFAULT);
    if (req->lines == 0 || req->lines > GPIOHANDLES_MAX) return umockdev_ioctl_client_complete(client, -1, EINVAL);
    for (std::uint32_t i = 0; i < req->lines; ++i) {
      const auto offset = lineAt(req->lineoffsets[i]);
      if (!offset) return umockdev_ioctl_client_complete(client, -1, EINVAL);
      if (lines[*offset].use != Use::Free) return umockdev_ioctl_client_complete(client, -1, EBUSY);
    }
    const int id = nextHandle++;
    awaitingConnection.push_back(id);
    const int fd = open(handlePath.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      const int error = errno;
      awaitingConnection.pop_back();
      return umockdev_ioctl_client_complete(client, -1, error);
    }
    // A handle whose fd number is free again for this open was closed.
    for (auto it = handles.begin(); it != handles.end();) {
      const int stale = it->first;
      ++it;
      if (handles.at(stale).fd == fd) dropHandle(stale);
    }
    struct stat opened {};
    fstat(fd, &opened);
    Handle handle{{}, (req->flags & GPIOHANDLE_REQUEST_OUTPUT) != 0, fd, opened.st_dev, opened.st_ino};
    const std::string consumer(req->consumer_label, strnlen(req->consumer_label, sizeof(req->consumer_label)));
    for (std::uint32_t i = 0; i < req->lines; ++i) {
      Line& line = lines[req->lineoffsets[i]];
      handle.offsets.push_back(req->lineoffsets[i]);
      line.use = handle.output ? Use::Output : Use::Input;
      line.consumer = consumer;
      line.handle = id;
      if (handle.output) {
        line.high = req->default_values[i] != 0;
        line.history.push_back({line.high, monotonicNow(nullptr)});
      }
    }
    handles.emplace(id, std::move(handle));
    req->fd = fd;
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  void lineEvent(UMockdevIoctlClient* client) {
    IoctlArgument<gpioevent_request> request(client);
    auto* req = request.get();
    if (!req) return umockdev_ioctl_client_complete(client, -1, EFAULT);
    const auto offset = lineAt(req->lineoffset);
    if (!offset) return umockdev_ioctl_client_complete(client, -1, EINVAL);
    Line& line = lines[*offset];
    if (line.use != Use::Free) return umockdev_ioctl_client_complete(client, -1, EBUSY);
    // A socket pair rather than a pipe: a send to a reader that has gone fails instead of
    // raising SIGPIPE. Reads, polls and timeouts are the same.
    int ends[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0)
      return umockdev_ioctl_client_complete(client, -1, errno);
    line.use = Use::Events;
    line.consumer.assign(req->consumer_label, strnlen(req->consumer_label, sizeof(req->consumer_label)));
    line.eventWriter = ends[1];
    line.eventFlags = req->eventflags;
    req->fd = ends[0];
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  void handleValues(UMockdevIoctlClient* client, bool set) {
    const auto known = handleOfClient.find(client);
    if (known == handleOfClient.end() || !handles.contains(known->second))
      return umockdev_ioctl_client_complete(client, -1, EBADF);
    const Handle& handle = handles.at(known->second);
    IoctlArgument<gpiohandle_data> data(client);
    if (!data.get()) return umockdev_ioctl_client_complete(client, -1, EFAULT);
    if (set && !handle.output) return umockdev_ioctl_client_complete(client, -1, EPERM);
    for (std::size_t i = 0; i < handle.offsets.size(); ++i) {
      Line& line = lines[handle.offsets[i]];
      if (set) {
        line.high = data.get()->values[i] != 0;
        line.history.push_back({line.high, monotonicNow(nullptr)});
      } else {
        data.get()->values[i] = line.high ? 1 : 0;
      }
    }
    umockdev_ioctl_client_complete(client, 0, 0);
  }
};

namespace {

using State = EmulatedGpioChip::State;

gboolean onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer userData) {
  auto* state = static_cast<State*>(userData);
  std::lock_guard lock(state->mutex);
  const std::string devnode = umockdev_ioctl_client_get_devnode(client);
  const gulong request = umockdev_ioctl_client_get_request(client);
  if (devnode == state->handlePath) {
    if (request == GPIOHANDLE_GET_LINE_VALUES_IOCTL || request == GPIOHANDLE_SET_LINE_VALUES_IOCTL)
      state->handleValues(client, request == GPIOHANDLE_SET_LINE_VALUES_IOCTL);
    else
      umockdev_ioctl_client_complete(client, -1, ENOTTY);
  } else if (request == GPIO_GET_CHIPINFO_IOCTL) {
    state->chipInfo(client);
  } else if (request == GPIO_GET_LINEINFO_IOCTL) {
    state->lineInfo(client);
  } else if (request == GPIO_GET_LINEHANDLE_IOCTL) {
    state->lineHandle(client);
  } else if (request == GPIO_GET_LINEEVENT_IOCTL) {
    state->lineEvent(client);
  } else {
    umockdev_ioctl_client_complete(client, -1, ENOTTY);
  }
  return TRUE;
}

void onClientConnected(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer userData) {
  auto* state = static_cast<State*>(userData);
  std::lock_guard lock(state->mutex);
  if (state->handlePath != umockdev_ioctl_client_get_devnode(client) || state->awaitingConnection.empty()) return;
  state->handleOfClient[client] = state->awaitingConnection.front();
  state->awaitingConnection.pop_front();
}

std::atomic<unsigned> nextMinor{0};

}  // namespace

EmulatedGpioChip::EmulatedGpioChip(UMockdevTestbed* testbed, std::string name, std::string label,
                                   std::vector<std::string> lineNames)
    : testbed_(testbed), state_(std::make_unique<State>()) {
  state_->name = std::move(name);
  state_->label = std::move(label);
  state_->path = "/dev/" + state_->name;
  state_->handlePath = "/dev/emulated-gpio/" + state_->name + "-handle";
  for (auto& lineName : lineNames) {
    State::Line line;
    line.name = std::move(lineName);
    state_->lines.push_back(std::move(line));
  }

  // The node has contents so that it is a regular file, not a pty (libgpiod lstat()s it), and
  // "dev" ends in a newline, which libgpiod strips before comparing it with the node's numbers.
  const std::string dev = "254:" + std::to_string(nextMinor++);
  const std::string syspath = "/sys/devices/platform/" + state_->name;
  const std::string description = "P: /devices/platform/" + state_->name + "\nN: " + state_->name +
                                  "=00\nE: SUBSYSTEM=gpio\nE: DEVNAME=/dev/" + state_->name + "\nA: dev=" + dev + "\n";
  GError* error = nullptr;
  if (!umockdev_testbed_add_from_string(testbed_, description.c_str(), &error))
    g_error("emulated GPIO chip %s: %s", state_->name.c_str(), error->message);
  umockdev_testbed_set_attribute(testbed_, syspath.c_str(), "dev", (dev + "\n").c_str());

  gchar* root = umockdev_testbed_get_root_dir(testbed_);
  const std::string rootDir = root;
  g_free(root);
  const std::string busLink = rootDir + "/sys/bus/gpio/devices/" + state_->name;
  if (!g_file_test(busLink.c_str(), G_FILE_TEST_EXISTS)) {
    g_mkdir_with_parents((rootDir + "/sys/bus/gpio/devices").c_str(), 0755);
    if (symlink(("../../../devices/platform/" + state_->name).c_str(), busLink.c_str()) != 0)
      g_error("emulated GPIO chip %s: linking %s: %s", state_->name.c_str(), busLink.c_str(), std::strerror(errno));
  }
  g_mkdir_with_parents((rootDir + "/dev/emulated-gpio").c_str(), 0755);
  std::ofstream(rootDir + state_->handlePath) << '\0';

  handler_ = umockdev_ioctl_base_new();
  g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(onIoctl), state_.get());
  g_signal_connect(handler_, "client-connected", G_CALLBACK(onClientConnected), state_.get());
  for (const std::string* node : {&state_->path, &state_->handlePath})
    if (!umockdev_testbed_attach_ioctl(testbed_, node->c_str(), handler_, &error))
      g_error("emulated GPIO chip %s: attaching %s: %s", state_->name.c_str(), node->c_str(), error->message);
}

EmulatedGpioChip::~EmulatedGpioChip() {
  for (const std::string* node : {&state_->path, &state_->handlePath})
    umockdev_testbed_detach_ioctl(testbed_, node->c_str(), nullptr);
  g_signal_handlers_disconnect_by_data(handler_, state_.get());
  g_object_unref(handler_);
  std::lock_guard lock(state_->mutex);
  for (auto& line : state_->lines) state_->release(line);
}

std::string EmulatedGpioChip::path() const { return state_->path; }

Result<Microseconds> EmulatedGpioChip::drive(const std::string& lineName, bool high) {
  std::lock_guard lock(state_->mutex);
  State::Line* line = state_->find(lineName);
  if (!line) return fail(ErrorCode::NotFound, "emulated GPIO chip " + state_->name + " has no line " + lineName);
  state_->refresh(*line);
  if (line->use == State::Use::Output || line->use == State::Use::OtherProgram)
    return fail(ErrorCode::InvalidState, "line " + lineName + " is an output: the hardware cannot drive it");
  if (line->high == high)
    return fail(ErrorCode::InvalidState, "line " + lineName + " is already " + (high ? "high" : "low") + ": no edge");
  std::int64_t nanoseconds = 0;
  const Microseconds at = monotonicNow(&nanoseconds);
  line->high = high;
  const std::uint32_t wanted = high ? GPIOEVENT_REQUEST_RISING_EDGE : GPIOEVENT_REQUEST_FALLING_EDGE;
  if (line->use == State::Use::Events && (line->eventFlags & wanted)) {
    gpioevent_data event{static_cast<std::uint64_t>(nanoseconds),
                         high ? std::uint32_t{GPIOEVENT_EVENT_RISING_EDGE} : std::uint32_t{GPIOEVENT_EVENT_FALLING_EDGE}};
    if (send(line->eventWriter, &event, sizeof(event), MSG_NOSIGNAL | MSG_DONTWAIT) != sizeof(event))
      return fail(ErrorCode::Io, "line " + lineName + ": writing the edge event: " + std::strerror(errno));
  }
  return at;
}

std::vector<LevelChange> EmulatedGpioChip::history(const std::string& lineName) const {
  std::lock_guard lock(state_->mutex);
  const State::Line* line = state_->find(lineName);
  return line ? line->history : std::vector<LevelChange>{};
}

Status EmulatedGpioChip::hold(const std::string& lineName, std::string consumer) {
  std::lock_guard lock(state_->mutex);
  State::Line* line = state_->find(lineName);
  if (!line) return fail(ErrorCode::NotFound, "emulated GPIO chip " + state_->name + " has no line " + lineName);
  state_->refresh(*line);
  if (line->use != State::Use::Free) return fail(ErrorCode::InvalidState, "line " + lineName + " is held already");
  line->use = State::Use::OtherProgram;
  line->consumer = std::move(consumer);
  return {};
}

}  // namespace scanstation::testing
