// `rayfarm keygen -o NAME` as a user meets it: the two files, their modes, their contents
// (checked with libzmq itself, not with rayfarm's own key code), and refusal to overwrite.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zmq.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

class Keygen : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("rayfarm_keygen_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    // Runs `rayfarm keygen ARGS` under `umask` with a time bound; returns the exit code and
    // keeps stderr in err_.
    int Run(const std::string& args, const std::string& umask = "022") {
        const std::string err = (dir_ / "stderr").string();
        const std::string command = "umask " + umask + " && timeout 60 " +
                                    std::string(RAYFARM_BIN_DIR) + "/rayfarm keygen " + args +
                                    " >/dev/null 2>" + err + " </dev/null";
        const int status = std::system(command.c_str());
        err_ = Slurp(err);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    static std::string Slurp(const std::string& path) {
        std::ifstream in(path);
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
    }
    static mode_t ModeOf(const std::string& path) {
        struct stat info {};
        EXPECT_EQ(::stat(path.c_str(), &info), 0) << path;
        return info.st_mode & 07777;
    }

    fs::path dir_;
    std::string err_;
};

TEST_F(Keygen, WritesASecretKeyOnlyItsOwnerReadsAndItsPublicKey) {
    ASSERT_EQ(Run("-o " + Path("w1")), 0) << err_;
    EXPECT_EQ(ModeOf(Path("w1.key")), 0600u);
    EXPECT_EQ(ModeOf(Path("w1.pub")), 0644u);
    const std::string secret = Slurp(Path("w1.key")), publicKey = Slurp(Path("w1.pub"));
    ASSERT_EQ(secret.size(), 41u);  // 40 Z85 characters and a newline
    ASSERT_EQ(publicKey.size(), 41u);
    char derived[41] = {};
    ASSERT_EQ(zmq_curve_public(derived, secret.substr(0, 40).c_str()), 0);
    EXPECT_EQ(std::string(derived), publicKey.substr(0, 40));
    EXPECT_NE(secret, publicKey);
}

TEST_F(Keygen, ModeIsExactUnderAnyUmask) {
    ASSERT_EQ(Run("-o " + Path("open"), "000"), 0) << err_;
    ASSERT_EQ(Run("-o " + Path("strict"), "077"), 0) << err_;
    EXPECT_EQ(ModeOf(Path("open.key")), 0600u);
    EXPECT_EQ(ModeOf(Path("strict.key")), 0600u);
}

TEST_F(Keygen, TwoRunsMakeDifferentKeys) {
    ASSERT_EQ(Run("-o " + Path("a")), 0) << err_;
    ASSERT_EQ(Run("-o " + Path("b")), 0) << err_;
    EXPECT_NE(Slurp(Path("a.key")), Slurp(Path("b.key")));
}

TEST_F(Keygen, RefusesToOverwriteAnExistingKey) {
    ASSERT_EQ(Run("-o " + Path("w1")), 0) << err_;
    const std::string secret = Slurp(Path("w1.key")), publicKey = Slurp(Path("w1.pub"));
    EXPECT_EQ(Run("-o " + Path("w1")), 2);
    EXPECT_NE(err_.find("exists"), std::string::npos) << err_;
    EXPECT_EQ(Slurp(Path("w1.key")), secret);
    EXPECT_EQ(Slurp(Path("w1.pub")), publicKey);

    // A lost NAME.pub is not silently regenerated over the NAME.key that is still there.
    fs::remove(Path("w1.pub"));
    EXPECT_EQ(Run("-o " + Path("w1")), 2);
    EXPECT_NE(err_.find("w1.key"), std::string::npos) << err_;
    EXPECT_EQ(Slurp(Path("w1.key")), secret);
    EXPECT_FALSE(fs::exists(Path("w1.pub")));
}

TEST_F(Keygen, NeedsAName) {
    EXPECT_NE(Run(""), 0);
    EXPECT_NE(err_.find("--output"), std::string::npos) << err_;
}

}  // namespace
