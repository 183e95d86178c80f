// What the project writes is private whatever the umask: files 0600 and folders 0700, also
// those that writers inside a staging folder create with their own modes; folders made by
// createPrivateDirectories are 0700; a temporary directory goes with everything in it.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "scanstation/common/files.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;

mode_t modeOf(const fs::path& path) {
  struct stat info {};
  EXPECT_EQ(::lstat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

// Every test runs under umask 0, so that a mode left to the umask would show as 0644 or 0777.
class PrivateFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    previousUmask_ = ::umask(0);
    dir_ = fs::temp_directory_path() / ("scanstation-private-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    ::umask(previousUmask_);
  }
  fs::path dir_;
  mode_t previousUmask_ = 0;
};

TEST_F(PrivateFiles, AnAtomicWriteIsOnlyTheOwnersToRead) {
  const fs::path file = dir_ / "measurements.json";
  ASSERT_TRUE(writeFileAtomically(file, std::string_view("{}")));
  EXPECT_EQ(modeOf(file), 0600u);
  ASSERT_TRUE(writeFile(dir_ / "frame.png", std::as_bytes(std::span("x", 1))));
  EXPECT_EQ(modeOf(dir_ / "frame.png"), 0600u);
}

TEST_F(PrivateFiles, AStagedFolderAndEverythingInItArePrivateOnceCommitted) {
  const fs::path target = dir_ / "recording";
  auto staging = StagingDirectory::create(target);
  ASSERT_TRUE(staging) << staging.error().message;
  EXPECT_EQ(modeOf(staging->path()), 0700u);
  // As a writer that knows nothing of modes makes them: 0777 folders, 0666 files under umask 0.
  fs::create_directories(staging->path() / "front-mid" / "extra");
  std::ofstream(staging->path() / "front-mid" / "00-white.png") << "frame";
  ASSERT_EQ(modeOf(staging->path() / "front-mid"), 0777u) << "the test's writer must make a loose folder";
  ASSERT_TRUE(staging->commit());
  EXPECT_EQ(modeOf(target), 0700u);
  EXPECT_EQ(modeOf(target / "front-mid"), 0700u);
  EXPECT_EQ(modeOf(target / "front-mid" / "extra"), 0700u);
  EXPECT_EQ(modeOf(target / "front-mid" / "00-white.png"), 0600u);
}

TEST_F(PrivateFiles, FoldersMadeForTheStoreAreOnlyTheOwnersToOpen) {
  const fs::path deep = dir_ / "data" / "scans" / "0123";
  ASSERT_TRUE(createPrivateDirectories(deep));
  EXPECT_EQ(modeOf(dir_ / "data"), 0700u);
  EXPECT_EQ(modeOf(dir_ / "data" / "scans"), 0700u);
  EXPECT_EQ(modeOf(deep), 0700u);
  ASSERT_TRUE(createPrivateDirectories(deep)) << "a folder that is there already is fine";
  std::ofstream(dir_ / "a-file") << "not a folder";
  auto blocked = createPrivateDirectories(dir_ / "a-file" / "below");
  ASSERT_FALSE(blocked);
  EXPECT_NE(blocked.error().message.find("a-file"), std::string::npos) << blocked.error().message;
}

TEST_F(PrivateFiles, ATemporaryDirectoryGoesWithEverythingInIt) {
  fs::path made;
  {
    auto work = TemporaryDirectory::create(dir_);
    ASSERT_TRUE(work) << work.error().message;
    made = work->path();
    EXPECT_EQ(modeOf(made), 0700u);
    fs::create_directories(made / "recording" / "front-mid");
    std::ofstream(made / "recording" / "front-mid" / "00-white.png") << "frame";
    TemporaryDirectory moved = std::move(*work);
    EXPECT_TRUE(fs::exists(made)) << "moving it hands it on, it does not remove it";
  }
  EXPECT_FALSE(fs::exists(made));
  EXPECT_TRUE(fs::is_empty(dir_));
  auto missing = TemporaryDirectory::create(dir_ / "no-such-parent");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no-such-parent"), std::string::npos);
}

}  // namespace
}  // namespace scanstation
