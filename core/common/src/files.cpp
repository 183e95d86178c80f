#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "scanstation/common/files.hpp"

namespace scanstation {
namespace fs = std::filesystem;

namespace {

std::string systemError(int err) { return std::strerror(err); }

// Files and folders hold biometric data: only the daemon's user may read them, whatever the umask.
constexpr mode_t kFileMode = 0600;
constexpr mode_t kFolderMode = 0700;

// The process and 64 random bits: names that concurrent writers never share.
std::string uniqueSuffix() {
  std::random_device device;
  char random[17];
  std::snprintf(random, sizeof random, "%08x%08x", unsigned(device()), unsigned(device()));
  return std::to_string(::getpid()) + "-" + random;
}

// Writes all of `bytes` to a new file at `path`; on failure the partial file is removed.
Status writeNewFile(const fs::path& path, std::span<const std::byte> bytes, bool sync) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, kFileMode);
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

// Whatever the writers inside a staging folder created (with their own modes, or the umask's),
// it ends private: files 0600, folders 0700; what is so already is left alone. Links are left as
// they are (chmod would follow them).
Status makeTreePrivate(const fs::path& root) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::file_status status = it->symlink_status(ec);
    if (ec) break;
    if (status.type() != fs::file_type::directory && status.type() != fs::file_type::regular) continue;
    const mode_t wanted = status.type() == fs::file_type::directory ? kFolderMode : kFileMode;
    if (mode_t(status.permissions() & fs::perms::mask) == wanted) continue;
    if (::chmod(it->path().c_str(), wanted) != 0)
      return fail(ErrorCode::Io, it->path().string() + ": cannot make private: " + systemError(errno));
  }
  if (ec) return fail(ErrorCode::Io, root.string() + ": cannot list to make private: " + ec.message());
  return {};
}

}  // namespace

Status syncDirectory(const fs::path& folder) {
  const fs::path path = folder.empty() ? fs::path(".") : folder;
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return fail(ErrorCode::Io, path.string() + ": cannot open to sync: " + systemError(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return fail(ErrorCode::Io, path.string() + ": fsync failed: " + systemError(err));
  return {};
}

Status createPrivateDirectories(const fs::path& folder) {
  std::error_code ec;
  if (folder.empty() || fs::is_directory(folder, ec)) return {};
  if (Status s = createPrivateDirectories(folder.parent_path()); !s) return s;
  if (::mkdir(folder.c_str(), kFolderMode) != 0) {
    if (errno == EEXIST && fs::is_directory(folder, ec)) return {};  // made meanwhile by another writer
    return fail(ErrorCode::Io, folder.string() + ": cannot create: " + systemError(errno));
  }
  return syncDirectory(folder.parent_path());
}

Result<std::string> readFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) return fail(ErrorCode::NotFound, path.string() + ": no such file");
    return fail(ErrorCode::Io, path.string() + ": cannot open for reading: " + systemError(err));
  }
  // Read in one go into a string of the file's size (a stream iterator costs 5x more).
  struct stat info {};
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
  return syncDirectory(path.parent_path());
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
  if (::mkdir(staging.c_str(), kFolderMode) != 0)
    return fail(ErrorCode::Io, staging.string() + ": cannot create: " + systemError(errno));
  return StagingDirectory(std::move(staging), finalPath);
}

Status StagingDirectory::commit() {
  if (committed_) return fail(ErrorCode::InvalidState, final_.string() + ": already committed");
  if (Status s = makeTreePrivate(staging_); !s) return s;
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
  return syncDirectory(final_.parent_path());
}

StagingDirectory::~StagingDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

Result<TemporaryDirectory> TemporaryDirectory::create(const fs::path& parent) {
  fs::path folder = parent / ("work-" + uniqueSuffix());
  if (::mkdir(folder.c_str(), kFolderMode) != 0)
    return fail(ErrorCode::Io, folder.string() + ": cannot create: " + systemError(errno));
  return TemporaryDirectory(std::move(folder));
}

TemporaryDirectory::TemporaryDirectory(TemporaryDirectory&& other) noexcept : path_(std::move(other.path_)) {
  other.path_.clear();
}

TemporaryDirectory::~TemporaryDirectory() {
  if (path_.empty()) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace scanstation
