// rayfarm-bench-store: what the service's durable state (service/job_store.h) costs, in each
// synchronous mode: accepted tiles recorded per second (and the coordinator's CPU per tile:
// the benchmark's CPU column is this thread's CPU time), listing 5,000 jobs, and reopening a
// store after a restart. Google Benchmark; medians with
//   build/bin/rayfarm-bench-store --benchmark_repetitions=5 --benchmark_report_aggregates_only
// The stores live in $RAYFARM_BENCH_STATE_DIR (default: a folder in the temporary directory);
// put it on the disk the service would use: on a tmpfs, synchronous=FULL costs nothing.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "common/util/check.h"
#include "service/job_store.h"

namespace rayfarm::service {
namespace {

namespace fs = std::filesystem;

const char* ModeName(Durability durability) {
    switch (durability) {
        case Durability::kOff:
            return "off";
        case Durability::kNormal:
            return "normal";
        case Durability::kFull:
            return "full";
    }
    return "?";
}

fs::path BenchRoot() {
    static const fs::path root = [] {
        const char* chosen = std::getenv("RAYFARM_BENCH_STATE_DIR");
        fs::path path = chosen ? fs::path(chosen)
                               : fs::temp_directory_path() /
                                     ("rayfarm-bench-store-" + std::to_string(::getpid()));
        fs::remove_all(path);
        std::fprintf(stderr, "stores in %s\n", path.c_str());
        return path;
    }();
    return root;
}

// One store per mode and purpose, opened once and kept for every run of a benchmark.
JobStore& StoreFor(const std::string& purpose, Durability durability) {
    static std::map<std::string, std::unique_ptr<JobStore>> stores;
    const std::string key = purpose + "-" + ModeName(durability);
    auto& store = stores[key];
    if (!store) {
        JobStoreOptions options;
        options.durability = durability;
        Expected<JobStore> opened = JobStore::Open(BenchRoot() / key, options);
        if (!opened) std::fprintf(stderr, "%s\n", opened.status().message().c_str());
        RAYFARM_CHECK(opened.ok());
        store = std::make_unique<JobStore>(std::move(*opened));
    }
    return *store;
}

JobId CreateJob(JobStore& store, const std::string& name, int64_t tileCount) {
    Expected<BlobPut> blob = store.PutBlob("camera { } # " + name);
    RAYFARM_CHECK(blob.ok());
    NewJob job;
    job.name = name;
    job.owner = "bench";
    job.settings = std::string(200, 's');
    job.bundle = {"scene.sdl", "sdl", {{"scene.sdl", blob->hash}}};
    job.tileCount = tileCount;
    Expected<JobId> id = store.CreateJob(job);
    RAYFARM_CHECK(id.ok());
    return *id;
}

// One accepted tile per iteration, each a new tile of one job (the tile count is left
// unknown, so the index never runs out), with a result of range(0) bytes.
void RecordTile(benchmark::State& state, Durability durability) {
    JobStore& store = StoreFor("tiles", durability);
    static std::map<Durability, std::pair<JobId, int64_t>> next;  // job, next tile
    if (!next.contains(durability)) next[durability] = {CreateJob(store, "tiles", 0), 0};
    auto& [job, tile] = next[durability];
    const std::string result(size_t(state.range(0)), 'r');
    for (auto _ : state) {
        Expected<Outcome> recorded = store.RecordTile(job, tile++, result, "bench-worker");
        RAYFARM_CHECK(recorded.ok() && *recorded == Outcome::kApplied);
    }
    state.SetItemsProcessed(state.iterations());
    state.SetBytesProcessed(state.iterations() * state.range(0));
}

// Every one of 5,000 jobs, in pages of range(0), as the dashboard lists them.
void ListJobs(benchmark::State& state, Durability durability) {
    constexpr int kJobs = 5000;
    JobStore& store = StoreFor("jobs", durability);
    Expected<JobPage> existing = store.ListJobs({std::nullopt, 1, JobOrder::kNewestFirst, {}});
    RAYFARM_CHECK(existing.ok());
    const JobId have = existing->jobs.empty() ? 0 : existing->jobs.front().id;
    for (JobId id = have; id < kJobs; ++id) CreateJob(store, "job " + std::to_string(id), 400);
    for (auto _ : state) {
        JobQuery query;
        query.limit = int(state.range(0));
        query.order = JobOrder::kNewestFirst;
        size_t listed = 0;
        while (true) {
            Expected<JobPage> page = store.ListJobs(query);
            RAYFARM_CHECK(page.ok());
            listed += page->jobs.size();
            if (!page->next) break;
            query.after = page->next;
        }
        RAYFARM_CHECK(listed == kJobs);
        benchmark::DoNotOptimize(listed);
    }
    state.SetItemsProcessed(state.iterations() * kJobs);
}

// A restart: opening (checks included: header, quick_check, foreign_key_check) a store of
// 5,000 jobs and 2,000 accepted tiles of 32 KiB, then reading one job's tiles as a resume does.
void ReopenAfterRestart(benchmark::State& state, Durability durability) {
    const fs::path dir = BenchRoot() / (std::string("restart-") + ModeName(durability));
    static std::map<Durability, JobId> prepared;
    if (!prepared.contains(durability)) {
        JobStoreOptions options;
        options.durability = Durability::kOff;  // filling is not what is measured
        Expected<JobStore> store = JobStore::Open(dir, options);
        RAYFARM_CHECK(store.ok());
        JobId job = 0;
        for (int i = 0; i < 5000; ++i) job = CreateJob(*store, "job", 2000);
        const std::string result(32768, 'r');
        for (int t = 0; t < 2000; ++t) RAYFARM_CHECK(store->RecordTile(job, t, result).ok());
        prepared[durability] = job;
    }
    JobStoreOptions options;
    options.durability = durability;
    for (auto _ : state) {
        Expected<JobStore> store = JobStore::Open(dir, options);
        RAYFARM_CHECK(store.ok());
        size_t bytes = 0;
        RAYFARM_CHECK(store
                          ->ForEachTile(prepared[durability],
                                        [&](const AcceptedTile& tile) {
                                            bytes += tile.result.size();
                                            return Status::Ok();
                                        })
                          .ok());
        RAYFARM_CHECK(bytes == size_t{2000} * 32768);
    }
}

void Register() {
    for (Durability mode : {Durability::kOff, Durability::kNormal, Durability::kFull}) {
        const std::string name = ModeName(mode);
        // 256 bytes: a 4-pixel tile's result, 4 KiB: a 16-pixel one (3.1 KB), 32 KiB: larger.
        benchmark::RegisterBenchmark(("RecordTile/" + name).c_str(), RecordTile, mode)
            ->Arg(256)
            ->Arg(4096)
            ->Arg(32768)
            ->MinTime(0.5)
            ->UseRealTime();  // tiles/s by the wall clock; the CPU column stays CPU
        benchmark::RegisterBenchmark(("ListJobs5000/" + name).c_str(), ListJobs, mode)
            ->Arg(100)
            ->Arg(5000)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark(("ReopenAfterRestart/" + name).c_str(), ReopenAfterRestart,
                                     mode)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(3)
            ->UseRealTime();
    }
}

}  // namespace
}  // namespace rayfarm::service

int main(int argc, char** argv) {
    rayfarm::service::Register();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::filesystem::remove_all(rayfarm::service::BenchRoot());
    return 0;
}
