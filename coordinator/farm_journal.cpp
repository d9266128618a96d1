#include "coordinator/farm_journal.h"

#include "common/farm/convert.h"

namespace rayfarm::coordinator {

std::string DefaultJournalPath(const std::string& outputPath) {
    return outputPath + ".rayfarm-journal";
}

JournalHeader JournalHeaderOf(const std::string& bundleHash,
                              const proto::RenderSettings& settings) {
    return JournalHeader{bundleHash, settings.SerializeAsString()};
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
        proto::TileResult message;
        if (!message.ParseFromString(contents.records[i])) {
            return Status::Error(where + "not a tile result" + fresh);
        }
        Expected<render::TileResult> result = farm::FromProto(message);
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
