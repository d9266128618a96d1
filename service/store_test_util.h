#pragma once

// Fixtures shared by the store's tests (test code only: linked into service_test).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "service/job_store.h"

namespace rayfarm::service::testing_util {

// A fresh folder per test, removed after it.
class StoreTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("rayfarm-store-test-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    std::string DatabasePath() const { return (dir_ / JobStore::kDatabaseFile).string(); }

    JobStore OpenOrDie(JobStoreOptions options = {}) {
        Expected<JobStore> store = JobStore::Open(dir_, std::move(options));
        if (!store) ADD_FAILURE() << store.status().message();
        RAYFARM_CHECK(store.ok());
        return std::move(*store);
    }

    static std::string ReadBytes(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    static void WriteBytes(const std::string& path, const std::string& bytes) {
        std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    }

    // A job whose bundle is one scene file, stored first.
    static NewJob SceneJob(JobStore& store, const std::string& name, int64_t tileCount = 16) {
        const std::string scene = "camera { } # " + name;
        Expected<BlobPut> put = store.PutBlob(scene);
        RAYFARM_CHECK(put.ok());
        NewJob job;
        job.name = name;
        job.owner = "alice";
        job.settings = std::string("spp=4\0seed=1", 12);
        job.bundle = {"scene.sdl", "sdl", {{"scene.sdl", put->hash}}};
        job.tileCount = tileCount;
        return job;
    }
    static JobId CreateOrDie(JobStore& store, const NewJob& job) {
        Expected<JobId> id = store.CreateJob(job);
        if (!id) ADD_FAILURE() << id.status().message();
        RAYFARM_CHECK(id.ok());
        return *id;
    }

    std::filesystem::path dir_;
};

}  // namespace rayfarm::service::testing_util
