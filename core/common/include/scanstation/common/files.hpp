#pragma once
// File access with the project's error style, and writes that never leave half a file or
// half a folder behind: readers either see the old state or the complete new one.
//
// Everything written here is private to the daemon's user: files 0600, folders 0700, set
// explicitly rather than left to the umask (what the files hold is biometric data). A write
// that is renamed into place is durable once it returns: the file is synced, then the folder
// that names it.

#include <filesystem>
#include <span>
#include <string>

#include "scanstation/common/error.hpp"

namespace scanstation {

Result<std::string> readFile(const std::filesystem::path& path);

// Writes a whole file in place (for files inside a StagingDirectory, which is synced as a whole).
Status writeFile(const std::filesystem::path& path, std::span<const std::byte> bytes);

// Writes to a temporary file beside `path`, flushes it to disk, renames it over `path`, then
// flushes the folder's entry of it.
Status writeFileAtomically(const std::filesystem::path& path, std::span<const std::byte> bytes);
Status writeFileAtomically(const std::filesystem::path& path, std::string_view text);

// Creates `folder` and whichever of its parents are missing, each new one 0700 and its entry
// flushed to disk in its parent, so that a crash cannot lose a folder that a file was synced into.
Status createPrivateDirectories(const std::filesystem::path& folder);

// Flushes a folder's entries (a rename into it, a file created in it) to disk.
Status syncDirectory(const std::filesystem::path& folder);

// A folder that is filled under a temporary name and appears under its final name only on
// commit(). If it is destroyed before commit() (an error, an exception), the temporary folder
// and everything in it is removed. The final folder must not exist yet: nothing is overwritten.
class StagingDirectory {
 public:
  static Result<StagingDirectory> create(const std::filesystem::path& finalPath);

  StagingDirectory(StagingDirectory&& other) noexcept;
  StagingDirectory& operator=(StagingDirectory&&) = delete;
  StagingDirectory(const StagingDirectory&) = delete;
  ~StagingDirectory();

  // Where to write while staging. commit() makes everything below it private (files 0600,
  // folders 0700, whoever created them) and flushes it to disk first.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& finalPath() const { return final_; }
  Status commit();

 private:
  StagingDirectory(std::filesystem::path staging, std::filesystem::path final);
  std::filesystem::path staging_;
  std::filesystem::path final_;
  bool committed_ = false;
};

// A private folder (0700) for work in progress, removed with everything in it when destroyed;
// what is to be kept is moved out of it before.
class TemporaryDirectory {
 public:
  // A new folder of a random name under `parent`, which must exist.
  static Result<TemporaryDirectory> create(const std::filesystem::path& parent);

  TemporaryDirectory(TemporaryDirectory&& other) noexcept;
  TemporaryDirectory& operator=(TemporaryDirectory&&) = delete;
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  ~TemporaryDirectory();

  const std::filesystem::path& path() const { return path_; }

 private:
  explicit TemporaryDirectory(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;  // empty once moved from
};

}  // namespace scanstation
