#include "coordinator/journal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace rayfarm::coordinator {
namespace {

using std::chrono::milliseconds;

class JournalTest : public testing::Test {
protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("rayfarm-journal-test-" + std::to_string(::getpid()) + "-" +
                testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
        path_ = (dir_ / "out.rayfarm-journal").string();
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    std::string Bytes() const {
        std::ifstream in(path_, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    void Overwrite(const std::string& bytes) const {
        std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes;
    }

    // A journal of `count` records whose payloads differ in length and content.
    std::vector<std::string> WriteRecords(int count) const {
        Expected<JournalWriter> writer = JournalWriter::Create(path_, header_, milliseconds(0));
        EXPECT_TRUE(writer.ok()) << writer.status().message();
        std::vector<std::string> payloads;
        for (int i = 0; i < count; ++i) {
            std::string payload(size_t(7 * i + 1), char('a' + i % 26));
            payload[0] = char(i);  // a zero byte in the first, arbitrary bytes after
            EXPECT_TRUE(writer->Append(payload).ok());
            payloads.push_back(payload);
        }
        return payloads;
    }

    std::filesystem::path dir_;
    std::string path_;
    JournalHeader header_{"scene-hash-0123", std::string("settings\0bytes", 14)};
};

TEST_F(JournalTest, ReadsBackTheHeaderAndEveryRecordInOrder) {
    const std::vector<std::string> payloads = WriteRecords(20);
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_TRUE(read.ok()) << read.status().message();
    EXPECT_EQ(read->header, header_);
    EXPECT_EQ(read->records, payloads);
    EXPECT_EQ(read->validBytes, Bytes().size());
    EXPECT_EQ(read->droppedBytes, 0u);
}

TEST_F(JournalTest, AnEmptyPayloadIsARecordToo) {
    Expected<JournalWriter> writer = JournalWriter::Create(path_, header_, milliseconds(1000));
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Append("").ok());
    ASSERT_TRUE(writer->Append("x").ok());
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_TRUE(read.ok());
    EXPECT_EQ(read->records, (std::vector<std::string>{"", "x"}));
}

// A kill -9 in the middle of a write leaves any prefix of the file. Every cut keeps exactly
// the records that were whole before it, never a partial one, and never fails once the
// header is whole.
TEST_F(JournalTest, ATruncationAtAnyByteKeepsExactlyTheWholeRecords) {
    const std::vector<std::string> payloads = WriteRecords(6);
    const std::string full = Bytes();
    const size_t headerEnd = full.size() - [&] {
        size_t records = 0;
        for (const std::string& p : payloads) records += 8 + p.size();
        return records;
    }();
    for (size_t cut = 0; cut <= full.size(); ++cut) {
        Overwrite(full.substr(0, cut));
        Expected<JournalContents> read = ReadJournal(path_);
        if (cut < headerEnd) {
            EXPECT_FALSE(read.ok()) << "cut at " << cut;
            continue;
        }
        ASSERT_TRUE(read.ok()) << "cut at " << cut << ": " << read.status().message();
        size_t end = headerEnd;
        size_t whole = 0;
        while (whole < payloads.size() && end + 8 + payloads[whole].size() <= cut) {
            end += 8 + payloads[whole].size();
            ++whole;
        }
        ASSERT_EQ(read->records.size(), whole) << "cut at " << cut;
        for (size_t i = 0; i < whole; ++i) EXPECT_EQ(read->records[i], payloads[i]);
        EXPECT_EQ(read->validBytes, end);
        EXPECT_EQ(read->droppedBytes, cut - end);
    }
}

// A damaged byte anywhere in a record ends the journal there: that record and every one after
// it are dropped, whatever they hold.
TEST_F(JournalTest, ADamagedRecordDropsItAndEverythingAfter) {
    const std::vector<std::string> payloads = WriteRecords(5);
    const std::string full = Bytes();
    Expected<JournalContents> intact = ReadJournal(path_);
    ASSERT_TRUE(intact.ok());
    // Where record 2 starts: the end of the file less records 2, 3 and 4.
    size_t record2 = full.size();
    for (size_t i = 2; i < payloads.size(); ++i) record2 -= 8 + payloads[i].size();
    for (size_t at = record2; at < record2 + 8 + payloads[2].size(); ++at) {
        std::string damaged = full;
        damaged[at] = char(damaged[at] ^ 0x5a);
        Overwrite(damaged);
        Expected<JournalContents> read = ReadJournal(path_);
        ASSERT_TRUE(read.ok()) << "byte " << at;
        ASSERT_EQ(read->records.size(), 2u) << "byte " << at;
        EXPECT_EQ(read->validBytes, record2);
    }
}

TEST_F(JournalTest, ContinueCutsTheTornTailAndAppendsAfterTheLastGoodRecord) {
    std::vector<std::string> payloads = WriteRecords(3);
    const std::string full = Bytes();
    Overwrite(full.substr(0, full.size() - 3));  // the third record torn
    Expected<JournalContents> torn = ReadJournal(path_);
    ASSERT_TRUE(torn.ok());
    ASSERT_EQ(torn->records.size(), 2u);
    {
        Expected<JournalWriter> writer = JournalWriter::Continue(path_, *torn, milliseconds(0));
        ASSERT_TRUE(writer.ok()) << writer.status().message();
        ASSERT_TRUE(writer->Append("after the crash").ok());
    }
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_TRUE(read.ok());
    payloads.pop_back();
    payloads.push_back("after the crash");
    EXPECT_EQ(read->records, payloads);
    EXPECT_EQ(read->droppedBytes, 0u);
}

TEST_F(JournalTest, CreateReplacesAnOldJournal) {
    WriteRecords(4);
    JournalHeader other{"another scene", "other settings"};
    { ASSERT_TRUE(JournalWriter::Create(path_, other, milliseconds(0)).ok()); }
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_TRUE(read.ok());
    EXPECT_EQ(read->header, other);
    EXPECT_TRUE(read->records.empty());
}

TEST_F(JournalTest, RefusesWhatIsNotAJournalAndNamesTheFile) {
    Overwrite("P6\n1 1\n255\nabc");
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.status().message().find(path_), std::string::npos);
    EXPECT_NE(read.status().message().find("not a rayfarm journal"), std::string::npos);

    Expected<JournalContents> missing = ReadJournal((dir_ / "missing").string());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("missing"), std::string::npos);
}

TEST_F(JournalTest, RefusesAnotherVersion) {
    WriteRecords(1);
    std::string bytes = Bytes();
    bytes[8] = char(kJournalVersion + 1);
    Overwrite(bytes);
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.status().message().find("version"), std::string::npos);
}

// A length field damaged to claim up to the record limit must not make the reader allocate
// it: the file does not hold that many bytes.
TEST_F(JournalTest, AHugeClaimedLengthIsCheckedAgainstTheFile) {
    WriteRecords(2);
    std::string bytes = Bytes();
    Expected<JournalContents> intact = ReadJournal(path_);
    ASSERT_TRUE(intact.ok());
    const size_t lastRecord = bytes.size() - (8 + 8);  // record 1 holds 8 bytes
    bytes[lastRecord + 3] = char(0x3f);                // length ~1 GiB
    Overwrite(bytes);
    Expected<JournalContents> read = ReadJournal(path_);
    ASSERT_TRUE(read.ok());
    EXPECT_EQ(read->records.size(), 1u);
}

TEST_F(JournalTest, CreateInAMissingFolderNamesThePath) {
    const std::string path = (dir_ / "no" / "such" / "folder" / "j").string();
    Expected<JournalWriter> writer = JournalWriter::Create(path, header_, milliseconds(0));
    ASSERT_FALSE(writer.ok());
    EXPECT_NE(writer.status().message().find(path), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::coordinator
