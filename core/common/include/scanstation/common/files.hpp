#pragma once
// File access with the project's error style, and writes that never leave half a file or
// half a folder behind: readers either see the old state or the complete new one.

#include <filesystem>
#include <span>
#include <string>

#include "scanstation/common/error.hpp"

namespace scanstation {

Result<std::string> readFile(const std::filesystem::path& path);

// Writes a whole file in place (for files inside a StagingDirectory, which is synced as a whole).
Status writeFile(const std::filesystem::path& path, std::span<const std::byte> bytes);

// Writes to a temporary file beside `path`, flushes it to disk, then renames it over `path`.
Status writeFileAtomically(const std::filesystem::path& path, std::span<const std::byte> bytes);
Status writeFileAtomically(const std::filesystem::path& path, std::string_view text);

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

  // Where to write while staging. commit() flushes everything below it to disk first.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& finalPath() const { return final_; }
  Status commit();

 private:
  StagingDirectory(std::filesystem::path staging, std::filesystem::path final);
  std::filesystem::path staging_;
  std::filesystem::path final_;
  bool committed_ = false;
};

}  // namespace scanstation
