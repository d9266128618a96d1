#include "common/net/authorized_keys.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/net/curve_key_files.h"

namespace rayfarm::net {
namespace {

namespace fs = std::filesystem;

class AuthorizedKeysTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("rayfarm_allowlist_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    // A fresh key pair whose public half is in the directory as NAME.pub.
    CurveKeyPair Authorize(const std::string& name) {
        Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
        EXPECT_TRUE(pair.ok());
        Write(name + ".pub", pair->publicKey.z85() + "\n");
        return *pair;
    }
    void Write(const std::string& fileName, const std::string& text) {
        std::ofstream(dir_ / fileName) << text;
    }
    static CurveKey FreshPublicKey() { return GenerateCurveKeyPair()->publicKey; }

    fs::path dir_;
};

TEST_F(AuthorizedKeysTest, KnowsEachKeyByItsFileName) {
    const CurveKeyPair alice = Authorize("alice"), bob = Authorize("bob");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok()) << keys.status().message();
    EXPECT_EQ(keys->size(), 2u);
    EXPECT_EQ(keys->Authorize(alice.publicKey), "alice");
    EXPECT_EQ(keys->Authorize(bob.publicKey), "bob");
    EXPECT_EQ(keys->Authorize(FreshPublicKey()), std::nullopt);
    // A secret key is not its public key.
    EXPECT_EQ(keys->Authorize(alice.secretKey), std::nullopt);
}

TEST_F(AuthorizedKeysTest, MissingDirectoryIsAnErrorNotAnEmptyList) {
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open((dir_ / "absent").string());
    ASSERT_FALSE(keys.ok());
    EXPECT_NE(keys.status().message().find("absent"), std::string::npos);
}

TEST_F(AuthorizedKeysTest, RemovingAFileRevokesAndAddingOneAdmitsAtOnce) {
    const CurveKeyPair alice = Authorize("alice");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    ASSERT_EQ(keys->Authorize(alice.publicKey), "alice");
    fs::remove(dir_ / "alice.pub");
    EXPECT_EQ(keys->Authorize(alice.publicKey), std::nullopt);
    EXPECT_EQ(keys->size(), 0u);
    const CurveKeyPair carol = Authorize("carol");
    EXPECT_EQ(keys->Authorize(carol.publicKey), "carol");
}

TEST_F(AuthorizedKeysTest, AdmittedNowListsEveryKeyWithItsNameAsTheDirectoryIsNow) {
    const CurveKeyPair alice = Authorize("alice");
    const CurveKeyPair bob = Authorize("bob");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    std::unordered_map<std::string, std::string> admitted = keys->AdmittedNow();
    EXPECT_EQ(admitted.size(), 2u);
    EXPECT_EQ(admitted[alice.publicKey.z85()], "alice");
    EXPECT_EQ(admitted[bob.publicKey.z85()], "bob");
    fs::remove(dir_ / "alice.pub");
    admitted = keys->AdmittedNow();
    EXPECT_EQ(admitted.count(alice.publicKey.z85()), 0u);
    EXPECT_EQ(admitted.size(), 1u);
    fs::remove_all(dir_);  // unreadable: nobody, not the last list
    EXPECT_TRUE(keys->AdmittedNow().empty());
}

TEST_F(AuthorizedKeysTest, ReplacingAFilesKeyRevokesTheOldKey) {
    const CurveKeyPair first = Authorize("alice");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    ASSERT_EQ(keys->Authorize(first.publicKey), "alice");
    const CurveKeyPair second = Authorize("alice");  // rewritten in place, same size
    EXPECT_EQ(keys->Authorize(second.publicKey), "alice");
    EXPECT_EQ(keys->Authorize(first.publicKey), std::nullopt);
}

TEST_F(AuthorizedKeysTest, NonKeysAreIgnoredAndBadKeysAdmitNobody) {
    const CurveKeyPair alice = Authorize("alice");
    const CurveKeyPair hidden = Authorize(".hidden");
    Write("notes.txt", "not a key\n");
    Write("broken.pub", "not a key\n");
    Write("bad name.pub", FreshPublicKey().z85());
    fs::create_directory(dir_ / "folder.pub");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    EXPECT_EQ(keys->size(), 1u);
    EXPECT_EQ(keys->Authorize(alice.publicKey), "alice");
    EXPECT_EQ(keys->Authorize(hidden.publicKey), std::nullopt);
}

TEST_F(AuthorizedKeysTest, SymbolicLinksAreFollowedAsKubernetesSecretsNeed) {
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    ASSERT_TRUE(pair.ok());
    fs::create_directory(dir_ / "..data");
    std::ofstream(dir_ / "..data" / "alice.pub") << pair->publicKey.z85();
    fs::create_symlink("..data/alice.pub", dir_ / "alice.pub");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    EXPECT_EQ(keys->Authorize(pair->publicKey), "alice");
}

TEST_F(AuthorizedKeysTest, OneKeyInTwoFilesIsKnownByTheFirstName) {
    const CurveKeyPair bob = Authorize("bob");
    Write("alice.pub", bob.publicKey.z85());
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    EXPECT_EQ(keys->Authorize(bob.publicKey), "alice");
    fs::remove(dir_ / "alice.pub");
    EXPECT_EQ(keys->Authorize(bob.publicKey), "bob");
}

TEST_F(AuthorizedKeysTest, DirectoryThatDisappearsAuthorizesNobody) {
    const CurveKeyPair alice = Authorize("alice");
    Expected<AuthorizedKeys> keys = AuthorizedKeys::Open(dir_.string());
    ASSERT_TRUE(keys.ok());
    ASSERT_EQ(keys->Authorize(alice.publicKey), "alice");
    fs::remove_all(dir_);
    EXPECT_EQ(keys->Authorize(alice.publicKey), std::nullopt);
    // Once it is back, so is the key.
    fs::create_directories(dir_);
    Write("alice.pub", alice.publicKey.z85());
    EXPECT_EQ(keys->Authorize(alice.publicKey), "alice");
}

}  // namespace
}  // namespace rayfarm::net
