// The station's secrets: a credential systemd passed wins over the file configured outside
// systemd; that file is refused unless only the daemon's user can read it (each refusal says the
// command that fixes it); the operator's token and the station key are refused when weak or
// malformed, without their text in the message.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>

#include "scanstation/server/credentials.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;

// The bytes 0, 1, ..., 31, as hex and as base64.
constexpr std::string_view kKeyHex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
constexpr std::string_view kKeyBase64 = "AAECAwQFBgcICQoLDA0ODxAREhMUFRYXGBkaGxwdHh8=";
// What `head -c 32 /dev/urandom | base64` prints.
constexpr std::string_view kGoodToken = "q3J9mZ0u8yXvTfK2bL5nW7pR1sD4hG6jA9cE0iO2uY8=";

StationKey countingKey() {
  StationKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<unsigned char>(i);
  return key;
}

class Credentials : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("CREDENTIALS_DIRECTORY");
    std::string pattern = (fs::temp_directory_path() / "credentials-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    folder_ = pattern;
  }
  void TearDown() override {
    ::unsetenv("CREDENTIALS_DIRECTORY");
    fs::remove_all(folder_);
  }

  fs::path write(const std::string& name, const std::string& content,
                 fs::perms mode = fs::perms::owner_read | fs::perms::owner_write) {
    const fs::path file = folder_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << content;
    fs::permissions(file, mode);
    return file;
  }

  // A folder as systemd makes it for a unit's credentials.
  fs::path credentialsDirectory() {
    const fs::path directory = folder_ / "credentials";
    fs::create_directories(directory);
    ::setenv("CREDENTIALS_DIRECTORY", directory.c_str(), 1);
    return directory;
  }

  static std::string refusal(const fs::path& file) {
    auto secret = loadCredential("operator-token", file);
    EXPECT_FALSE(secret) << file << " was read";
    return secret ? std::string() : secret.error().message;
  }

  fs::path folder_;
};

TEST_F(Credentials, AFileOnlyTheDaemonsUserMayReadIsReadWithItsLineEndStripped) {
  EXPECT_EQ(loadCredential("operator-token", write("a", "secret\n")).value(), "secret");
  EXPECT_EQ(loadCredential("operator-token", write("b", "secret\r\n")).value(), "secret");
  EXPECT_EQ(loadCredential("operator-token", write("c", "secret")).value(), "secret");
  EXPECT_EQ(loadCredential("operator-token", write("d", "secret\n\n")).value(), "secret\n") << "one line end only";
  EXPECT_EQ(loadCredential("operator-token", write("e", "secret\n", fs::perms::owner_read)).value(), "secret")
      << "mode 0400";
  const std::string limit(kMaxCredentialBytes, 'k');
  EXPECT_EQ(loadCredential("operator-token", write("f", limit)).value(), limit);
}

TEST_F(Credentials, AFileOthersMayReadOrChangeIsRefusedWithTheChmodThatFixesIt) {
  using fs::perms;
  const perms rw = perms::owner_read | perms::owner_write;
  for (const auto& [name, mode, shown] : {std::tuple{"0644", rw | perms::group_read | perms::others_read, "mode 0644"},
                                          std::tuple{"0640", rw | perms::group_read, "mode 0640"},
                                          std::tuple{"0604", rw | perms::others_read, "mode 0604"},
                                          std::tuple{"0620", rw | perms::group_write, "mode 0620"},
                                          std::tuple{"0601", rw | perms::others_exec, "mode 0601"}}) {
    const fs::path file = write(name, "secret\n", mode);
    const std::string message = refusal(file);
    EXPECT_NE(message.find(shown), std::string::npos) << message;
    EXPECT_NE(message.find("chmod 600 " + file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("credential 'operator-token'"), std::string::npos) << message;
  }
}

TEST_F(Credentials, ALinkIsNotFollowedEvenToAGoodFile) {
  const fs::path target = write("target", "secret\n");
  fs::create_symlink(target, folder_ / "link");
  const std::string message = refusal(folder_ / "link");
  EXPECT_NE(message.find("symbolic link"), std::string::npos) << message;
}

TEST_F(Credentials, AFolderOrAFifoIsRefusedWithoutWaitingOnIt) {
  fs::create_directories(folder_ / "folder");
  fs::permissions(folder_ / "folder", fs::perms::owner_all);
  EXPECT_NE(refusal(folder_ / "folder").find("is a folder"), std::string::npos);
  ASSERT_EQ(::mkfifo((folder_ / "fifo").c_str(), 0600), 0);
  EXPECT_NE(refusal(folder_ / "fifo").find("not a regular file"), std::string::npos) << "and no writer was waited for";
}

TEST_F(Credentials, ATooLargeOrEmptyFileIsRefused) {
  EXPECT_NE(refusal(write("large", std::string(kMaxCredentialBytes + 1, 'k'))).find("at most 4096 bytes"),
            std::string::npos);
  EXPECT_NE(refusal(write("empty", "")).find("is empty"), std::string::npos);
  EXPECT_NE(refusal(write("newline", "\n")).find("is empty"), std::string::npos) << "a line end alone";
}

TEST_F(Credentials, AMissingFileIsNotFound) {
  auto secret = loadCredential("operator-token", folder_ / "missing");
  ASSERT_FALSE(secret);
  EXPECT_EQ(secret.error().code, ErrorCode::NotFound);
  EXPECT_NE(secret.error().message.find((folder_ / "missing").string() + ": does not exist"), std::string::npos)
      << secret.error().message;
}

TEST_F(Credentials, AFileOfAnotherUserIsRefusedWithTheChownThatFixesIt) {
  if (::geteuid() != 0) GTEST_SKIP() << "giving a file to another user needs root";
  const fs::path mine = write("mine", "secret\n");
  EXPECT_TRUE(loadCredential("operator-token", mine)) << "root's own";
  const fs::path theirs = write("theirs", "secret\n");
  ASSERT_EQ(::chown(theirs.c_str(), 65534, 65534), 0);
  const std::string message = refusal(theirs);
  EXPECT_NE(message.find("uid 65534"), std::string::npos) << message;
  EXPECT_NE(message.find("chown root " + theirs.string()), std::string::npos) << message;
}

TEST_F(Credentials, WithoutSystemdOrAFileTheMessageSaysHowToCreateTheCredential) {
  auto secret = loadCredential("station-key", std::nullopt);
  ASSERT_FALSE(secret);
  EXPECT_EQ(secret.error().code, ErrorCode::NotFound);
  EXPECT_NE(secret.error().message.find("not running under systemd"), std::string::npos) << secret.error().message;
  EXPECT_NE(
      secret.error().message.find("systemd-creds encrypt --name=station-key - /etc/credstore.encrypted/station-key"),
      std::string::npos)
      << secret.error().message;
}

TEST_F(Credentials, ACredentialFromSystemdWinsOverTheFile) {
  credentialsDirectory();
  write("credentials/operator-token", "from-systemd\n", fs::perms::owner_read);
  EXPECT_EQ(loadCredential("operator-token", write("file", "from-the-file\n")).value(), "from-systemd");
  EXPECT_EQ(loadCredential("operator-token", std::nullopt).value(), "from-systemd");
}

TEST_F(Credentials, ACredentialFromSystemdIsNotHeldToTheFilesModeRule) {
  // systemd writes it 0400 with an ACL entry for the service's user, which stat shows as 0440.
  credentialsDirectory();
  write("credentials/operator-token", "from-systemd\n", fs::perms::owner_read | fs::perms::group_read);
  EXPECT_EQ(loadCredential("operator-token", std::nullopt).value(), "from-systemd");
}

TEST_F(Credentials, ACredentialFromSystemdIsStillNoLinkAndNoEmptyFile) {
  const fs::path directory = credentialsDirectory();
  fs::create_symlink(write("elsewhere", "secret\n"), directory / "operator-token");
  EXPECT_NE(refusal(write("file", "from-the-file\n")).find("symbolic link"), std::string::npos)
      << "a bad credential is refused, not passed over for the file";
  write("credentials/station-key", "");
  auto key = loadCredential("station-key", std::nullopt);
  ASSERT_FALSE(key);
  EXPECT_NE(key.error().message.find("is empty"), std::string::npos) << key.error().message;
}

TEST_F(Credentials, ACredentialSystemdDidNotPassIsTakenFromTheFile) {
  credentialsDirectory();
  EXPECT_EQ(loadCredential("operator-token", write("file", "from-the-file\n")).value(), "from-the-file");
  auto secret = loadCredential("operator-token", std::nullopt);
  ASSERT_FALSE(secret);
  EXPECT_EQ(secret.error().code, ErrorCode::NotFound);
  EXPECT_NE(secret.error().message.find("systemd passed none"), std::string::npos) << secret.error().message;
}

TEST_F(Credentials, ANameCannotLeaveTheCredentialsDirectory) {
  credentialsDirectory();
  write("secret", "outside\n");
  for (const char* name : {"../secret", "", "..", "a/b"}) {
    auto secret = loadCredential(name, std::nullopt);
    ASSERT_FALSE(secret) << name;
    EXPECT_EQ(secret.error().code, ErrorCode::InvalidInput) << name;
  }
}

TEST(OperatorToken, ARandomTokenIsAccepted) {
  EXPECT_TRUE(checkOperatorToken(kGoodToken));
  EXPECT_TRUE(checkOperatorToken("0123456789abcdef0123456789abcdef")) << "32 characters, 16 different";
  EXPECT_TRUE(checkOperatorToken("0123456789012345678901234567890123")) << "10 different";
}

TEST(OperatorToken, AShortOrUnprintableTokenIsRefusedByPositionNotByItsText) {
  auto shortToken = checkOperatorToken(kGoodToken.substr(0, 31));
  ASSERT_FALSE(shortToken);
  EXPECT_NE(shortToken.error().message.find("is 31 characters long; it needs at least 32"), std::string::npos);
  for (const std::string& bad : {std::string(kGoodToken) + " x", std::string(kGoodToken) + "\tx",
                                 std::string(kGoodToken) + "\x7f", std::string(kGoodToken) + "\xc3\xa9"}) {
    auto refused = checkOperatorToken(bad);
    ASSERT_FALSE(refused) << bad;
    EXPECT_NE(refused.error().message.find("at character 45"), std::string::npos) << refused.error().message;
    EXPECT_EQ(refused.error().message.find(kGoodToken), std::string::npos) << "the token stays out of the message";
  }
}

TEST(OperatorToken, TheShippedExamplesAreRefusedAsTheyAreOrInsideAnother) {
  for (const char* example : {"example-operator-token-replace-me-000000", "EXAMPLE-Operator-Token-Replace-Me-000000",
                              "demo-operator-token-change-me-0123456789", "q3J9mZ0u8yXvTfK2-replace-me-bL5nW7pR1sD4",
                              "q3J9mZ0u8yXvTfK2-change-me-bL5nW7pR1sD4hG"}) {
    auto refused = checkOperatorToken(example);
    ASSERT_FALSE(refused) << example;
    EXPECT_NE(refused.error().message.find("example shipped in the docs"), std::string::npos)
        << refused.error().message;
  }
}

TEST(OperatorToken, AWeakTokenIsRefusedWithHowToMakeAGoodOne) {
  auto refused = checkOperatorToken("abcabcabcabcabcabcabcabcabcabcabcabc");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("only 3 different characters"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("head -c 32 /dev/urandom | base64"), std::string::npos);
  EXPECT_NE(refused.error().message.find("systemd-creds encrypt --name=operator-token"), std::string::npos);
  EXPECT_FALSE(checkOperatorToken("012345678001234567800123456780012345678")) << "9 different";
}

TEST(StationKey, SixtyFourHexDigitsOrTheBase64OfThirtyTwoBytesAreAKey) {
  EXPECT_EQ(parseStationKey(kKeyHex).value(), countingKey());
  std::string upper(kKeyHex);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(parseStationKey(upper).value(), countingKey());
  EXPECT_EQ(parseStationKey(kKeyBase64).value(), countingKey());
}

TEST(StationKey, AnythingElseIsRefusedWithHowToMakeOne) {
  const std::string hex(kKeyHex);
  const std::string base64(kKeyBase64);
  for (const std::string& bad :
       {hex.substr(1), hex + "0", "g" + hex.substr(1), hex.substr(0, 62) + " 0", base64.substr(1), base64 + "=",
        std::string("AAECAwQFBgcICQoLDA0ODxAREhMUFRYXGBkaGxwdHg=="), "-" + base64.substr(1), base64.substr(0, 43) + "A",
        std::string(), std::string("example-station-key-replace-me-00000000000")}) {
    auto refused = parseStationKey(bad);
    ASSERT_FALSE(refused) << "'" << bad << "'";
    EXPECT_EQ(refused.error().code, ErrorCode::InvalidInput);
    EXPECT_NE(refused.error().message.find("head -c 32 /dev/urandom | base64"), std::string::npos)
        << refused.error().message;
  }
}

TEST(StationKey, AKeyThatWasNotDrawnAtRandomIsRefused) {
  auto zeros = parseStationKey(std::string(64, '0'));
  ASSERT_FALSE(zeros);
  EXPECT_NE(zeros.error().message.find("only 1 different bytes of 32"), std::string::npos) << zeros.error().message;
  EXPECT_FALSE(parseStationKey("0011223344556677001122334455667700112233445566770011223344556677"))
      << "8 bytes, 4 times each";
}

TEST_F(Credentials, TheTokenAndTheKeyAreLoadedAndCheckedUnderTheirCredentialsNames) {
  credentialsDirectory();
  write("credentials/station-key", std::string(kKeyBase64) + "\n", fs::perms::owner_read);
  EXPECT_EQ(loadStationKey(std::nullopt).value(), countingKey());
  write("credentials/operator-token", std::string(kGoodToken) + "\n", fs::perms::owner_read);
  EXPECT_EQ(loadOperatorToken(std::nullopt).value(), kGoodToken);

  const fs::path weakToken = write("weak-token", "example-operator-token-replace-me-000000\n");
  const fs::path badKey = write("bad-key", "not a key\n");
  ::unsetenv("CREDENTIALS_DIRECTORY");
  auto token = loadOperatorToken(weakToken);
  ASSERT_FALSE(token);
  EXPECT_EQ(token.error().message.rfind("credential 'operator-token': the operator token contains", 0), 0u)
      << token.error().message;
  auto key = loadStationKey(badKey);
  ASSERT_FALSE(key);
  EXPECT_EQ(key.error().message.rfind("credential 'station-key': the station key is 9 characters long", 0), 0u)
      << key.error().message;
}

}  // namespace
}  // namespace scanstation::server
