#include "coordinator/farm_journal.h"

#include <algorithm>

#include "common/farm/convert.h"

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
    ReplayedTiles replayed;
    replayed.droppedBytes = contents.droppedBytes;
    for (size_t i = 0; i < contents.records.size(); ++i) {
        const std::string where = path + ": record " + std::to_string(i + 1) + ": ";
        proto::JournalRecord record;
        if (!record.ParseFromString(contents.records[i]) ||
            record.record_case() == proto::JournalRecord::RECORD_NOT_SET) {
            return Status::Error(where + "not a tile result" + fresh);
        }
        if (record.has_discard()) {
            const int index = record.discard().tile_index();
            if (index < 0 || index >= assembler.tileCount() || !assembler.HasTile(index)) {
                return Status::Error(where + "discards tile " + std::to_string(index) +
                                     ", which is not in the image" + fresh);
            }
            assembler.Remove(index);
            std::erase(replayed.tileIndices, index);
            continue;
        }
        Expected<render::TileResult> result = farm::FromProto(record.tile());
        if (!result.ok()) return Status::Error(where + result.status().message() + fresh);
        // The coordinator journals a tile once, when it first enters the image; a repeat
        // means the file is not what this coordinator wrote.
        bool accepted = false;
        if (Status s = assembler.Add(*result, &accepted); !s.ok()) {
            return Status::Error(where + s.message() + fresh);
        }
        const int index = result->tileIndex;
        if (!accepted) {
            return Status::Error(where + "tile " + std::to_string(index) + " a second time" +
                                 fresh);
        }
        replayed.tileIndices.push_back(index);
    }
    return replayed;
}

}  // namespace rayfarm::coordinator
