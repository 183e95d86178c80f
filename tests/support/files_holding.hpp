#pragma once
// What a test of "nothing of it is left" greps for: every file under a folder whose bytes hold a
// needle (a scan's id, a measurement's exact text, a format's magic).

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace scanstation::test {

inline std::vector<std::filesystem::path> filesHolding(const std::filesystem::path& folder, const std::string& needle) {
  std::vector<std::filesystem::path> found;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder))
    if (entry.is_regular_file()) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (bytes.find(needle) != std::string::npos) found.push_back(entry.path());
    }
  return found;
}

}  // namespace scanstation::test
