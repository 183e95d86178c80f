// The main of every test against umockdev's emulated devices. umockdev works by LD_PRELOAD, so
// the test runs itself again under umockdev-wrapper when it was started without it (from ctest
// or by hand alike). Where the wrapper is missing or the emulation does not take, the test
// says why and exits 77, which CTest reports as skipped: it never passes without having run.

#include <gtest/gtest.h>
#include <umockdev.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

constexpr int kSkipped = 77;

bool preloaded() {
  const char* preload = std::getenv("LD_PRELOAD");
  return preload != nullptr && std::string(preload).find("libumockdev-preload") != std::string::npos;
}

// umockdev_in_mock_environment() only answers once a testbed exists (it looks at the
// redirected /sys).
bool emulationWorks() {
  UMockdevTestbed* testbed = umockdev_testbed_new();
  const bool works = umockdev_in_mock_environment();
  g_object_unref(testbed);
  return works;
}

int runUnderWrapper(const std::vector<std::string>& arguments) {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    std::fprintf(stderr, "cannot find this test's own program (/proc/self/exe): %s\n", error.message().c_str());
    return kSkipped;
  }
  // ASan insists on coming first in the library list, which the preload breaks; GLib's
  // one-off allocations would read as leaks.
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  setenv("ASAN_OPTIONS", (asan + (asan.empty() ? "" : ":") + "verify_asan_link_order=0:detect_leaks=0").c_str(), 1);
  // Once only: a wrapper whose preload this test does not recognise must not loop.
  if (std::getenv("SCANSTATION_UNDER_UMOCKDEV_WRAPPER") != nullptr) {
    std::fprintf(stderr, "umockdev-wrapper ran, but its preload is not in LD_PRELOAD: skipped\n");
    return kSkipped;
  }
  setenv("SCANSTATION_UNDER_UMOCKDEV_WRAPPER", "1", 1);
  std::vector<std::string> command{"umockdev-wrapper", self.string()};
  command.insert(command.end(), arguments.begin() + 1, arguments.end());
  std::vector<char*> argv;
  for (auto& argument : command) argv.push_back(argument.data());
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "umockdev-wrapper is not installed (scripts/setup.sh installs umockdev): skipped\n");
  return kSkipped;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> arguments(argv, argv + argc);
  testing::InitGoogleTest(&argc, argv);
  if (GTEST_FLAG_GET(list_tests)) return RUN_ALL_TESTS();
  if (!preloaded()) return runUnderWrapper(arguments);
  if (!emulationWorks()) {
    std::fprintf(stderr, "umockdev's emulation did not take (UMOCKDEV_DIR is not in effect): skipped\n");
    return kSkipped;
  }
  return RUN_ALL_TESTS();
}
