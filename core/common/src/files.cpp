#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

#include "scanstation/common/files.hpp"

namespace scanstation {
namespace fs = std::filesystem;

namespace {

std::string systemError(int err) { return std::strerror(err); }

std::string uniqueSuffix() {
  std::random_device device;
  return std::to_string(::getpid()) + "-" + std::to_string(device() % 1000000);
}

Status syncPath(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return fail(ErrorCode::Io, path.string() + ": cannot open to sync: " + systemError(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return fail(ErrorCode::Io, path.string() + ": fsync failed: " + systemError(err));
  return {};
}

// Writes all of `bytes` to a new file at `path`; on failure the partial file is removed.
Status writeNewFile(const fs::path& path, std::span<const std::byte> bytes, bool sync) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(ErrorCode::Io, path.string() + ": cannot create: " + systemError(errno));
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(path.c_str());
      return fail(ErrorCode::Io, path.string() + ": write failed: " + systemError(err));
    }
    written += static_cast<std::size_t>(n);
  }
  if ((sync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    return fail(ErrorCode::Io, path.string() + ": flush failed: " + systemError(err));
  }
  return {};
}

}  // namespace

Result<std::string> readFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) return fail(ErrorCode::NotFound, path.string() + ": no such file");
    return fail(ErrorCode::Io, path.string() + ": cannot open for reading: " + systemError(err));
  }
  // Read in one go into a string of the file's size (a stream iterator costs 5x more).
  struct stat info{};
  std::string data;
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode)) data.resize(std::size_t(info.st_size));
  std::size_t filled = 0;
  char probe[4096];
  while (true) {
    // Once the expected size is read, probe for more (a file that grew, or no size known)
    // without first doubling the buffer.
    const bool full = filled == data.size();
    const ssize_t n = full ? ::read(fd, probe, sizeof probe) : ::read(fd, data.data() + filled, data.size() - filled);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return fail(ErrorCode::Io, path.string() + ": read failed: " + systemError(err));
    }
    if (n == 0) break;
    if (full) data.append(probe, std::size_t(n));
    filled += std::size_t(n);
  }
  ::close(fd);
  data.resize(filled);
  return data;
}

Status writeFile(const fs::path& path, std::span<const std::byte> bytes) { return writeNewFile(path, bytes, false); }

Status writeFileAtomically(const fs::path& path, std::span<const std::byte> bytes) {
  const fs::path temp = path.string() + ".tmp-" + uniqueSuffix();
  if (auto ok = writeNewFile(temp, bytes, true); !ok) return ok;
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return fail(ErrorCode::Io, path.string() + ": rename failed: " + systemError(err));
  }
  return {};
}

Status writeFileAtomically(const fs::path& path, std::string_view text) {
  return writeFileAtomically(path, std::as_bytes(std::span(text.data(), text.size())));
}

StagingDirectory::StagingDirectory(fs::path staging, fs::path final)
    : staging_(std::move(staging)), final_(std::move(final)) {}

StagingDirectory::StagingDirectory(StagingDirectory&& other) noexcept
    : staging_(std::move(other.staging_)), final_(std::move(other.final_)), committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object owns nothing any more
}

Result<StagingDirectory> StagingDirectory::create(const fs::path& finalPath) {
  std::error_code ec;
  if (fs::exists(finalPath, ec))
    return fail(ErrorCode::InvalidInput, finalPath.string() + ": already exists; choose a new folder");
  fs::path parent = finalPath.parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec))
    return fail(ErrorCode::NotFound, parent.string() + ": parent folder does not exist");
  fs::path staging = parent / ("." + finalPath.filename().string() + ".partial-" + uniqueSuffix());
  if (!fs::create_directory(staging, ec))
    return fail(ErrorCode::Io, staging.string() + ": cannot create: " + ec.message());
  return StagingDirectory(std::move(staging), finalPath);
}

Status StagingDirectory::commit() {
  if (committed_) return fail(ErrorCode::InvalidState, final_.string() + ": already committed");
  // One syncfs for the whole folder instead of an fsync per file: the folder only becomes
  // visible under its final name once everything in it is on disk.
  const int fd = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return fail(ErrorCode::Io, staging_.string() + ": cannot open to sync: " + systemError(errno));
  const int rc = ::syncfs(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return fail(ErrorCode::Io, staging_.string() + ": syncfs failed: " + systemError(err));
  std::error_code ec;
  if (fs::exists(final_, ec))
    return fail(ErrorCode::InvalidInput, final_.string() + ": appeared while writing; not overwritten");
  fs::rename(staging_, final_, ec);
  if (ec) return fail(ErrorCode::Io, final_.string() + ": cannot move staged folder in place: " + ec.message());
  committed_ = true;
  fs::path parent = final_.parent_path();
  return syncPath(parent.empty() ? fs::path(".") : parent, O_RDONLY | O_DIRECTORY);
}

StagingDirectory::~StagingDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

}  // namespace scanstation
