#include "cli/submission_request.h"

#include <gtest/gtest.h>

#include "api/stored_settings.h"
#include "api/submission.h"
#include "cli/render_setting_flags.h"
#include "common/farm/bundle.h"
#include "common/farm/convert.h"
#include "service/blob_hash.h"
#include "service/job_store.h"

namespace rayfarm::cli {
namespace {

const std::string kScene = std::string(RAYFARM_SOURCE_DIR) + "/tests/data/farm/features.sdl";

// What `rayfarm submit` sends, checked by the server's own submission check: the job it would
// store renders exactly the settings `rayfarm render` resolves from the same scene and flags.
TEST(SubmissionRequest, TheServiceStoresTheSettingsRenderWouldUse) {
    Expected<farm::FarmScene> scene = farm::ReadFarmScene(kScene, scene::SceneFormat::kSdl);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    RenderSettingFlags flags;
    flags.width = 50;  // a flag wins over the scene's 96; the rest come from the scene
    flags.seed = 77;
    flags.filter = "box";
    const render::RenderSettings settings = MergeSettings(flags, scene->image);
    const SubmissionRequest request = BuildSubmission(scene->bundle, settings, "", "ann", 4);
    EXPECT_EQ(request.blobs.size(), 2u);  // the scene and its texture
    for (const auto& [hash, bytes] : request.blobs) EXPECT_EQ(service::BlobHash(bytes), hash);
    EXPECT_EQ(request.body.at("name"), scene->bundle.mainFile);
    EXPECT_EQ(request.body.at("priority"), 4);

    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    ASSERT_TRUE(store.ok());
    api::CheckedSubmission before = api::CheckSubmission(request.body, *store);
    EXPECT_EQ(before.httpStatus, 409);
    EXPECT_EQ(before.missing.size(), 2u);
    for (const auto& [hash, bytes] : request.blobs) ASSERT_TRUE(store->PutBlob(bytes).ok());
    api::CheckedSubmission checked = api::CheckSubmission(request.body, *store);
    ASSERT_TRUE(checked.job) << checked.error;
    Expected<render::RenderSettings> stored = api::DecodeStoredSettings(checked.job->settings);
    ASSERT_TRUE(stored.ok());
    EXPECT_TRUE(farm::SameSettings(*stored, settings));
    EXPECT_EQ(stored->width, 50);
    EXPECT_EQ(stored->samplesPerAxis, 2);  // features.sdl's "samples 2"
    EXPECT_EQ(checked.job->owner, "ann");
    EXPECT_EQ(checked.job->bundle.format, "sdl");
}

}  // namespace
}  // namespace rayfarm::cli
