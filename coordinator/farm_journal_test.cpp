#include "coordinator/farm_journal.h"

#include <gtest/gtest.h>

#include "common/farm/convert.h"

namespace rayfarm::coordinator {
namespace {

// A 3x2-tile frame with a Gaussian filter, so tiles carry band partials as real ones do.
class ReplayJournalTest : public testing::Test {
protected:
    ReplayJournalTest()
        : filter_(render::FilterKind::kGaussian, 2, 0.5f), layout_(24, 16, 8, filter_) {
        render::RenderSettings settings;
        settings.width = 24;
        settings.height = 16;
        settings.tileSize = 8;
        farm::ToProto(settings, &settings_);
        header_ = JournalHeaderOf("bundle-hash", settings_);
    }

    // The result a coordinator journals for tile `index`: pixels that fit the layout.
    proto::TileResult Message(int index) const {
        render::TileResult result;
        result.tileIndex = index;
        result.rect = layout_.Tile(index);
        for (int y = result.rect.y0; y < result.rect.y1; ++y) {
            for (int x = result.rect.x0; x < result.rect.x1; ++x) {
                if (layout_.IsInterior(result.rect, x, y)) {
                    result.interiorPixels.push_back(Color(float(index)));
                }
            }
        }
        layout_.ForEachBorderPartial(
            result.rect, [&](int, int, int) { result.borderPartials.push_back(Color(0.25f)); });
        proto::TileResult message;
        farm::ToProto(result, farm::TileKey{7, index, 1}, &message);
        return message;
    }
    std::string Record(int index) const { return TileRecord(Message(index)); }

    JournalContents Contents(std::vector<std::string> records) const {
        JournalContents contents;
        contents.header = header_;
        contents.records = std::move(records);
        return contents;
    }

    render::Filter filter_;
    render::FrameLayout layout_;
    proto::RenderSettings settings_;
    JournalHeader header_;
};

TEST_F(ReplayJournalTest, FeedsEveryJournalledTileIntoTheImage) {
    render::Assembler assembler(layout_, filter_);
    JournalContents contents = Contents({Record(4), Record(0), Record(2)});
    contents.droppedBytes = 9;
    Expected<ReplayedTiles> replayed = ReplayJournal("j", contents, header_, assembler);
    ASSERT_TRUE(replayed.ok()) << replayed.status().message();
    EXPECT_EQ(replayed->tileIndices, (std::vector<int>{4, 0, 2}));
    EXPECT_EQ(replayed->droppedBytes, 9u);
    EXPECT_EQ(assembler.tilesDone(), 3);
    EXPECT_TRUE(assembler.HasTile(4) && assembler.HasTile(0) && assembler.HasTile(2));
}

TEST_F(ReplayJournalTest, RefusesAJournalOfAnotherSceneOrOtherSettings) {
    render::Assembler assembler(layout_, filter_);
    JournalHeader otherScene = header_;
    otherScene.sceneHash = "another-hash";
    Expected<ReplayedTiles> scene =
        ReplayJournal("j", Contents({Record(0)}), otherScene, assembler);
    ASSERT_FALSE(scene.ok());
    EXPECT_NE(scene.status().message().find("another scene"), std::string::npos);

    proto::RenderSettings moreSamples = settings_;
    moreSamples.set_samples_per_axis(settings_.samples_per_axis() + 1);
    Expected<ReplayedTiles> settings = ReplayJournal(
        "j", Contents({Record(0)}), JournalHeaderOf("bundle-hash", moreSamples), assembler);
    ASSERT_FALSE(settings.ok());
    EXPECT_NE(settings.status().message().find("other render settings"), std::string::npos);
    EXPECT_EQ(assembler.tilesDone(), 0);
}

TEST_F(ReplayJournalTest, RefusesRecordsThatAreNotTilesOfThisLayout) {
    {
        render::Assembler assembler(layout_, filter_);
        Expected<ReplayedTiles> garbage =
            ReplayJournal("j", Contents({Record(0), "\xff\xff\xff"}), header_, assembler);
        ASSERT_FALSE(garbage.ok());
        EXPECT_NE(garbage.status().message().find("record 2"), std::string::npos);
    }
    {
        render::Assembler assembler(layout_, filter_);
        proto::TileResult message = Message(5);
        message.mutable_key()->set_tile_index(6);  // the frame has six tiles: 0 to 5
        Expected<ReplayedTiles> outside =
            ReplayJournal("j", Contents({Record(0), TileRecord(message)}), header_, assembler);
        ASSERT_FALSE(outside.ok());
        EXPECT_NE(outside.status().message().find("out of range"), std::string::npos);
    }
    {
        // Tile 1's pixels under tile 0's name: the wrong rectangle.
        render::Assembler assembler(layout_, filter_);
        proto::TileResult message = Message(1);
        message.mutable_key()->set_tile_index(0);
        Expected<ReplayedTiles> misfit =
            ReplayJournal("j", Contents({TileRecord(message)}), header_, assembler);
        ASSERT_FALSE(misfit.ok());
    }
    {
        render::Assembler assembler(layout_, filter_);
        Expected<ReplayedTiles> twice =
            ReplayJournal("j", Contents({Record(3), Record(3)}), header_, assembler);
        ASSERT_FALSE(twice.ok());
        EXPECT_NE(twice.status().message().find("a second time"), std::string::npos);
    }
    {
        // A bare tile result, as version 1 journalled them, is not a record.
        render::Assembler assembler(layout_, filter_);
        Expected<ReplayedTiles> bare =
            ReplayJournal("j", Contents({Message(0).SerializeAsString()}), header_, assembler);
        ASSERT_FALSE(bare.ok());
    }
    {
        render::Assembler assembler(layout_, filter_);
        Expected<ReplayedTiles> absent =
            ReplayJournal("j", Contents({Record(3), DiscardRecord(2)}), header_, assembler);
        ASSERT_FALSE(absent.ok());
        EXPECT_NE(absent.status().message().find("not in the image"), std::string::npos);
    }
}

// A liar's tiles were journalled when they went into the image; its discard records take them
// out again, and the honest result journalled later is the one a resume trusts.
TEST_F(ReplayJournalTest, ADiscardedTileIsNotReusedUntilJournalledAgain) {
    render::Assembler assembler(layout_, filter_);
    Expected<ReplayedTiles> replayed = ReplayJournal(
        "j",
        Contents({Record(1), Record(4), Record(2), DiscardRecord(4), DiscardRecord(1), Record(1)}),
        header_, assembler);
    ASSERT_TRUE(replayed.ok()) << replayed.status().message();
    EXPECT_EQ(replayed->tileIndices, (std::vector<int>{2, 1}));
    EXPECT_EQ(assembler.tilesDone(), 2);
    EXPECT_FALSE(assembler.HasTile(4));
}

}  // namespace
}  // namespace rayfarm::coordinator
