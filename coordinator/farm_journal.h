#pragma once

#include <string>
#include <vector>

#include "common/render/assembler.h"
#include "common/util/status.h"
#include "coordinator/journal.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::coordinator {

// What a farm render writes into its journal (journal.h holds the file format): which render
// it is, and every tile result the coordinator accepted. Socket-free, so resuming is tested
// without a farm.

// The journal's default place: beside the output image.
std::string DefaultJournalPath(const std::string& outputPath);

// The header of a render's journal: the scene bundle's content hash and the settings as their
// protobuf bytes, the same encoding every worker receives, so any change that could change a
// pixel changes the header.
JournalHeader JournalHeaderOf(const std::string& bundleHash, const proto::RenderSettings& settings);

// The records a farm render appends: a tile result that went into the image; a tile taken
// back out of it (verification caught the worker that sent it lying). Tiles to verify are
// journalled only once verified, so a resumed render trusts nothing a second opinion was
// still to check; a liar's unverified tiles were journalled when they went into the image,
// and its discard records take them out again on --resume.
std::string TileRecord(const proto::TileResult& accepted);
std::string DiscardRecord(int tileIndex);

// The tiles a journal gave back.
struct ReplayedTiles {
    std::vector<int> tileIndices;  // in the image, in journal order
    uint64_t droppedBytes = 0;     // a torn or damaged tail, not trusted
};

// Feeds every journalled tile result into `assembler`. Errors (the render must not resume
// from this journal; each names `path` and says what to do): a header of another scene or
// other settings; a record that is not a tile result or a discard, does not fit the
// assembler's layout, repeats a tile still in the image, or discards one not in it. Only the
// tiles still in the image at the journal's end are added (never one to be taken out again),
// and none when it errors.
Expected<ReplayedTiles> ReplayJournal(const std::string& path, const JournalContents& contents,
                                      const JournalHeader& expected, render::Assembler& assembler);

}  // namespace rayfarm::coordinator
