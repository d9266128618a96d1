#include "common/net/curve_key_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace rayfarm::net {
namespace {

namespace fs = std::filesystem;

class CurveKeyFilesTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("rayfarm_keyfiles_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    std::string Write(const std::string& name, const std::string& text, mode_t mode) {
        std::ofstream(Path(name)) << text;
        ::chmod(Path(name).c_str(), mode);
        return Path(name);
    }
    static std::string Slurp(const std::string& path) {
        std::ifstream in(path);
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
    }
    static mode_t ModeOf(const std::string& path) {
        struct stat info {};
        EXPECT_EQ(::stat(path.c_str(), &info), 0);
        return info.st_mode & 07777;
    }

    fs::path dir_;
};

TEST_F(CurveKeyFilesTest, WritesAPairThatReadsBack) {
    Expected<WrittenKeyPair> written = WriteNewKeyPair(Path("w1"));
    ASSERT_TRUE(written.ok()) << written.status().message();
    EXPECT_EQ(written->secretPath, Path("w1.key"));
    EXPECT_EQ(written->publicPath, Path("w1.pub"));
    EXPECT_EQ(ModeOf(written->secretPath), 0600u);
    EXPECT_EQ(ModeOf(written->publicPath), 0644u);

    Expected<CurveKeyPair> secret = ReadSecretKeyFile(written->secretPath);
    ASSERT_TRUE(secret.ok()) << secret.status().message();
    Expected<CurveKey> publicKey = ReadPublicKeyFile(written->publicPath);
    ASSERT_TRUE(publicKey.ok()) << publicKey.status().message();
    EXPECT_EQ(*publicKey, written->publicKey);
    EXPECT_EQ(secret->publicKey, *publicKey);  // derived from the secret, not read from .pub
}

TEST_F(CurveKeyFilesTest, ModeIsExactWhateverTheUmask) {
    const mode_t previous = ::umask(0077);
    Expected<WrittenKeyPair> strict = WriteNewKeyPair(Path("strict"));
    ::umask(0);
    Expected<WrittenKeyPair> open = WriteNewKeyPair(Path("open"));
    ::umask(previous);
    ASSERT_TRUE(strict.ok() && open.ok());
    EXPECT_EQ(ModeOf(strict->secretPath), 0600u);
    EXPECT_EQ(ModeOf(open->secretPath), 0600u);
    EXPECT_EQ(ModeOf(strict->publicPath), 0644u);
}

TEST_F(CurveKeyFilesTest, NeverOverwritesAndLeavesNothingBehind) {
    Expected<WrittenKeyPair> first = WriteNewKeyPair(Path("w1"));
    ASSERT_TRUE(first.ok());
    const std::string secretBefore = Slurp(first->secretPath);
    Expected<WrittenKeyPair> again = WriteNewKeyPair(Path("w1"));
    ASSERT_FALSE(again.ok());
    EXPECT_NE(again.status().message().find("exists"), std::string::npos);
    EXPECT_EQ(Slurp(first->secretPath), secretBefore);

    // Only NAME.key is there: refused, and the NAME.pub it would have written is absent.
    fs::remove(first->publicPath);
    ASSERT_FALSE(WriteNewKeyPair(Path("w1")).ok());
    EXPECT_FALSE(fs::exists(first->publicPath));
    EXPECT_EQ(Slurp(first->secretPath), secretBefore);

    // Only NAME.pub is there: refused, and no fresh NAME.key is left behind.
    Write("w2.pub", "stale\n", 0644);
    Expected<WrittenKeyPair> overPublic = WriteNewKeyPair(Path("w2"));
    ASSERT_FALSE(overPublic.ok());
    EXPECT_NE(overPublic.status().message().find("w2.pub"), std::string::npos);
    EXPECT_FALSE(fs::exists(Path("w2.key")));

    // A symbolic link where the secret goes is not followed to overwrite its target.
    Write("target", "precious\n", 0600);
    fs::create_symlink(Path("target"), Path("w3.key"));
    ASSERT_FALSE(WriteNewKeyPair(Path("w3")).ok());
    EXPECT_EQ(Slurp(Path("target")), "precious\n");
}

TEST_F(CurveKeyFilesTest, SecretKeyReadableByOthersIsRefusedWithTheFix) {
    Expected<WrittenKeyPair> written = WriteNewKeyPair(Path("w1"));
    ASSERT_TRUE(written.ok());
    for (mode_t mode : {0640, 0604, 0620, 0644}) {
        ::chmod(written->secretPath.c_str(), mode);
        Expected<CurveKeyPair> secret = ReadSecretKeyFile(written->secretPath);
        ASSERT_FALSE(secret.ok()) << std::oct << mode;
        EXPECT_NE(secret.status().message().find(written->secretPath), std::string::npos);
        EXPECT_NE(secret.status().message().find("chmod 600"), std::string::npos);
    }
    ::chmod(written->secretPath.c_str(), 0400);
    EXPECT_TRUE(ReadSecretKeyFile(written->secretPath).ok());
}

TEST_F(CurveKeyFilesTest, PublicFileGivenAsSecretIsNamedAsSuch) {
    Expected<WrittenKeyPair> written = WriteNewKeyPair(Path("w1"));
    ASSERT_TRUE(written.ok());
    ::chmod(written->publicPath.c_str(), 0600);
    Expected<CurveKeyPair> secret = ReadSecretKeyFile(written->publicPath);
    ASSERT_FALSE(secret.ok());
    EXPECT_NE(secret.status().message().find("public key file"), std::string::npos);
}

TEST_F(CurveKeyFilesTest, BadFilesGiveErrorsNamingTheFileAndTheProblem) {
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    ASSERT_TRUE(pair.ok());
    struct Case {
        std::string name, text, expected;
    };
    const Case cases[] = {
        {"empty.pub", "", "empty"},
        {"blank.pub", " \n\t\n", "empty"},
        {"short.pub", pair->publicKey.z85().substr(0, 30) + "\n", "this one has 30"},
        {"two.pub", pair->publicKey.z85() + "\n" + pair->publicKey.z85() + "\n", "this one has 81"},
        {"foreign.pub", std::string(39, 'a') + "~", "character 40"},
        {"large.pub", std::string(kMaxKeyFileBytes + 1, 'a'), "bytes"},
    };
    for (const Case& c : cases) {
        const std::string path = Write(c.name, c.text, 0600);
        Expected<CurveKey> key = ReadPublicKeyFile(path);
        ASSERT_FALSE(key.ok()) << c.name;
        EXPECT_NE(key.status().message().find(path), std::string::npos) << key.status().message();
        EXPECT_NE(key.status().message().find(c.expected), std::string::npos)
            << key.status().message();
    }
    Expected<CurveKey> missing = ReadPublicKeyFile(Path("missing.pub"));
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("No such file"), std::string::npos);
    Expected<CurveKey> directory = ReadPublicKeyFile(dir_.string());
    ASSERT_FALSE(directory.ok());
    EXPECT_NE(directory.status().message().find("not a regular file"), std::string::npos);

    // Whitespace around the key is fine (an editor's newline, a CRLF).
    const std::string padded = Write("padded.pub", "  " + pair->publicKey.z85() + "\r\n\n", 0644);
    Expected<CurveKey> key = ReadPublicKeyFile(padded);
    ASSERT_TRUE(key.ok()) << key.status().message();
    EXPECT_EQ(*key, pair->publicKey);
}

}  // namespace
}  // namespace rayfarm::net
