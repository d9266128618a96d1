#include "coordinator/farm_journal.h"

#include <algorithm>

#include "common/farm/convert.h"
#include "common/util/check.h"

namespace rayfarm::coordinator {

std::string DefaultJournalPath(const std::string& outputPath) {
    return outputPath + ".rayfarm-journal";
}

JournalHeader JournalHeaderOf(const std::string& bundleHash,
                              const proto::RenderSettings& settings) {
    return JournalHeader{bundleHash, settings.SerializeAsString()};
}

std::string TileRecord(const proto::TileResult& accepted) {
    proto::JournalRecord record;
    *record.mutable_tile() = accepted;
    return record.SerializeAsString();
}

std::string DiscardRecord(int tileIndex) {
    proto::JournalRecord record;
    record.mutable_discard()->set_tile_index(tileIndex);
    return record.SerializeAsString();
}

Expected<ReplayedTiles> ReplayJournal(const std::string& path, const JournalContents& contents,
                                      const JournalHeader& expected, render::Assembler& assembler) {
    const std::string fresh = "; render without --resume to start over";
    if (contents.header.sceneHash != expected.sceneHash) {
        return Status::Error(path + ": the journal is of another scene (bundle " +
                             contents.header.sceneHash + ", this one is " + expected.sceneHash +
                             ")" + fresh);
    }
    if (contents.header.settings != expected.settings) {
        return Status::Error(path + ": the journal is of other render settings" + fresh);
    }
    // Two passes: the first checks every record and finds each tile's last result not
    // discarded after it, the second adds only those. So the assembler never has to take a
    // tile back out (which would make it keep every partial: Assembler::Removal).
    ReplayedTiles replayed;
    replayed.droppedBytes = contents.droppedBytes;
    std::vector<size_t> lastRecord(size_t(assembler.tileCount()), 0);
    std::vector<bool> inImage(size_t(assembler.tileCount()));
    for (int index = 0; index < assembler.tileCount(); ++index) {
        inImage[size_t(index)] = assembler.HasTile(index);
    }
    for (size_t i = 0; i < contents.records.size(); ++i) {
        const std::string where = path + ": record " + std::to_string(i + 1) + ": ";
        proto::JournalRecord record;
        if (!record.ParseFromString(contents.records[i]) ||
            record.record_case() == proto::JournalRecord::RECORD_NOT_SET) {
            return Status::Error(where + "not a tile result" + fresh);
        }
        if (record.has_discard()) {
            const int index = record.discard().tile_index();
            if (index < 0 || index >= assembler.tileCount() || !inImage[size_t(index)]) {
                return Status::Error(where + "discards tile " + std::to_string(index) +
                                     ", which is not in the image" + fresh);
            }
            inImage[size_t(index)] = false;
            std::erase(replayed.tileIndices, index);
            continue;
        }
        Expected<render::TileResult> result = farm::FromProto(record.tile());
        if (!result.ok()) return Status::Error(where + result.status().message() + fresh);
        if (Status s = assembler.CheckShape(*result); !s.ok()) {
            return Status::Error(where + s.message() + fresh);
        }
        // The coordinator journals a tile once, when it first enters the image; a repeat
        // means the file is not what this coordinator wrote.
        const int index = result->tileIndex;
        if (inImage[size_t(index)]) {
            return Status::Error(where + "tile " + std::to_string(index) + " a second time" +
                                 fresh);
        }
        inImage[size_t(index)] = true;
        lastRecord[size_t(index)] = i;
        replayed.tileIndices.push_back(index);
    }
    for (const int index : replayed.tileIndices) {
        proto::JournalRecord record;
        RAYFARM_CHECK(record.ParseFromString(contents.records[lastRecord[size_t(index)]]));
        Expected<render::TileResult> result = farm::FromProto(record.tile());
        RAYFARM_CHECK(result.ok() && assembler.Add(*result).ok());  // checked in the first pass
    }
    return replayed;
}

}  // namespace rayfarm::coordinator
