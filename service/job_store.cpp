#include "service/job_store.h"

#include <limits>
#include <mutex>
#include <set>
#include <utility>

#include "service/blob_hash.h"
#include "service/job_store_impl.h"
#include "service/sqlite_connection.h"

namespace rayfarm::service {

std::string_view OutcomeName(Outcome outcome) {
    switch (outcome) {
        case Outcome::kApplied:
            return "applied";
        case Outcome::kNoChange:
            return "no change";
        case Outcome::kUnknownJob:
            return "unknown job";
        case Outcome::kRefused:
            return "refused";
    }
    return "unknown";
}

Expected<JobId> JobStore::CreateJob(const NewJob& job) {
    std::set<std::string_view> names;
    for (const BundleFile& file : job.bundle.files) {
        if (!names.insert(file.name).second) {
            return Status::Error("job \"" + job.name + "\": the bundle names \"" + file.name +
                                 "\" twice");
        }
    }
    if (!names.contains(job.bundle.mainFile)) {
        return Status::Error("job \"" + job.name + "\": the bundle's main file \"" +
                             job.bundle.mainFile + "\" is not one of its files");
    }
    if (job.tileCount < 0) {
        return Status::Error("job \"" + job.name + "\": a negative tile count");
    }
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<JobId> {
        std::string missing;
        for (const BundleFile& file : job.bundle.files) {
            Expected<bool> stored = impl_->BlobStored(file.hash);
            if (!stored) return stored.status();
            if (!*stored)
                missing += (missing.empty() ? "" : ", ") + file.name + " (" + file.hash + ")";
        }
        if (!missing.empty()) {
            return Status::Error("job \"" + job.name +
                                 "\": the bundle names blobs that are not stored: " + missing);
        }
        JobId id = 0;
        {
            SqliteStatement::Use use(impl_->insertJob);
            use.BindText(1, job.name)
                .BindText(2, job.owner)
                .Bind(3, job.priority)
                .BindBytes(4, job.settings)
                .BindText(5, job.bundle.mainFile)
                .BindText(6, job.bundle.format)
                .Bind(7, impl_->options.nowMs())
                .Bind(8, job.tileCount);
            RAYFARM_RETURN_IF_ERROR(use.Run("create a job"));
            id = impl_->connection.LastInsertRowId();
        }
        for (const BundleFile& file : job.bundle.files) {
            SqliteStatement::Use use(impl_->insertBundleFile);
            use.Bind(1, id).BindText(2, file.name).BindText(3, file.hash);
            RAYFARM_RETURN_IF_ERROR(use.Run("record a bundle file"));
        }
        RAYFARM_RETURN_IF_ERROR(impl_->AppendEvent(id, std::nullopt, JobState::kQueued, "created"));
        return id;
    });
}

Expected<std::optional<Job>> JobStore::GetJob(JobId id) {
    std::lock_guard guard(impl_->mutex);
    Job job;
    {
        SqliteStatement::Use use(impl_->selectJob);
        use.Bind(1, id);
        Expected<bool> row = use.Step("read a job");
        if (!row) return row.status();
        if (!*row) return std::optional<Job>();
        job.summary = Impl::ReadSummary(use);
        job.settings = use.Bytes(8);
        job.bundle.mainFile = use.Text(9);
        job.bundle.format = use.Text(10);
    }
    SqliteStatement::Use use(impl_->selectBundleFiles);
    use.Bind(1, id);
    Expected<std::vector<BundleFile>> files =
        Impl::ReadAll<BundleFile>(use, "read a job's bundle", [](const auto& row) {
            return BundleFile{row.Text(0), row.Text(1)};
        });
    if (!files) return files.status();
    job.bundle.files = std::move(*files);
    return std::optional<Job>(std::move(job));
}

Expected<JobPage> JobStore::ListJobs(const JobQuery& query) {
    if (query.limit < 1 || query.limit > kMaxJobsPerPage) {
        return Status::Error("a page holds 1 to " + std::to_string(kMaxJobsPerPage) +
                             " jobs, not " + std::to_string(query.limit));
    }
    const bool newestFirst = query.order == JobOrder::kNewestFirst;
    const JobId start =
        query.after.value_or(newestFirst ? std::numeric_limits<JobId>::max() : JobId(0));
    std::lock_guard guard(impl_->mutex);
    SqliteStatement& statement =
        query.state ? (newestFirst ? impl_->listNewestInState : impl_->listOldestInState)
                    : (newestFirst ? impl_->listNewest : impl_->listOldest);
    SqliteStatement::Use use(statement);
    use.Bind(1, start).Bind(2, query.limit);
    if (query.state) use.BindText(3, JobStateName(*query.state));
    Expected<std::vector<JobSummary>> jobs = impl_->ReadSummaries(use, "list jobs");
    if (!jobs) return jobs.status();
    JobPage page;
    page.jobs = std::move(*jobs);
    // A full page may be followed by more; the client's next call says (it may be empty).
    if (int(page.jobs.size()) == query.limit) page.next = page.jobs.back().id;
    return page;
}

Expected<std::vector<JobSummary>> JobStore::JobsInState(JobState state) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->jobsInState);
    use.BindText(1, JobStateName(state));
    return impl_->ReadSummaries(use, "list jobs by state");
}

Expected<std::vector<JobSummary>> JobStore::RunnableJobs() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->runnableJobs);
    return impl_->ReadSummaries(use, "list runnable jobs");
}

Expected<std::map<JobState, int64_t>> JobStore::CountJobsByState() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->countByState);
    std::map<JobState, int64_t> counts;
    while (true) {
        Expected<bool> row = use.Step("count jobs by state");
        if (!row) return row.status();
        if (!*row) return counts;
        if (std::optional<JobState> state = ParseJobState(use.Text(0))) {
            counts[*state] = use.Integer(1);
        }
    }
}

Expected<Outcome> JobStore::SetState(JobId id, JobState to, std::string_view reason) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        const JobState from = (*current)->state;
        if (from == to) return Outcome::kNoChange;
        if (!AllowedTransition(from, to)) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->updateState);
            use.Bind(1, id).BindText(2, JobStateName(to));
            RAYFARM_RETURN_IF_ERROR(use.Run("change a job's state"));
        }
        RAYFARM_RETURN_IF_ERROR(impl_->AppendEvent(id, from, to, reason));
        return Outcome::kApplied;
    });
}

Expected<Outcome> JobStore::SetPriority(JobId id, int64_t priority) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        if (IsFinal((*current)->state)) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->selectPriority);
            use.Bind(1, id);
            Expected<bool> row = use.Step("read a job's priority");
            if (!row) return row.status();
            if (*row && use.Integer(0) == priority) return Outcome::kNoChange;
        }
        SqliteStatement::Use use(impl_->updatePriority);
        use.Bind(1, id).Bind(2, priority);
        RAYFARM_RETURN_IF_ERROR(use.Run("change a job's priority"));
        return Outcome::kApplied;
    });
}

Expected<std::vector<StateChange>> JobStore::History(JobId id) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectHistory);
    use.Bind(1, id);
    return Impl::ReadAll<StateChange>(use, "read a job's history", [](const auto& row) {
        StateChange change;
        change.atMs = row.Integer(0);
        if (!row.IsNull(1)) change.from = ParseJobState(row.Text(1));
        change.to = ParseJobState(row.Text(2)).value_or(JobState::kFailed);
        change.reason = row.Text(3);
        return change;
    });
}

Expected<Outcome> JobStore::RecordTile(JobId id, int64_t tileIndex, std::string_view result,
                                       std::string_view worker) {
    if (tileIndex < 0) return Outcome::kRefused;
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        if (IsFinal((*current)->state)) return Outcome::kRefused;
        const int64_t tileCount = (*current)->tileCount;
        if (tileCount > 0 && tileIndex >= tileCount) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->insertTile);
            use.Bind(1, id)
                .Bind(2, tileIndex)
                .BindBytes(3, result)
                .Bind(4, impl_->options.nowMs())
                .BindText(5, worker);
            RAYFARM_RETURN_IF_ERROR(use.Run("record a tile"));
        }
        if (impl_->connection.Changes() == 0) return Outcome::kNoChange;
        SqliteStatement::Use use(impl_->countTile);
        use.Bind(1, id);
        RAYFARM_RETURN_IF_ERROR(use.Run("count a tile"));
        return Outcome::kApplied;
    });
}

Expected<Outcome> JobStore::DiscardTile(JobId id, int64_t tileIndex) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        {
            SqliteStatement::Use use(impl_->deleteTile);
            use.Bind(1, id).Bind(2, tileIndex);
            RAYFARM_RETURN_IF_ERROR(use.Run("discard a tile"));
        }
        if (impl_->connection.Changes() == 0) return Outcome::kNoChange;
        SqliteStatement::Use use(impl_->uncountTile);
        use.Bind(1, id);
        RAYFARM_RETURN_IF_ERROR(use.Run("uncount a tile"));
        return Outcome::kApplied;
    });
}

Expected<std::vector<int64_t>> JobStore::TileIndices(JobId id) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectTileIndices);
    use.Bind(1, id);
    return Impl::ReadAll<int64_t>(use, "list a job's tiles",
                                  [](const auto& row) { return row.Integer(0); });
}

Status JobStore::ForEachTile(JobId id, const std::function<Status(const AcceptedTile&)>& visit) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectTiles);
    use.Bind(1, id);
    AcceptedTile tile;
    while (true) {
        Expected<bool> row = use.Step("read a job's tiles");
        if (!row) return row.status();
        if (!*row) return Status::Ok();
        tile.index = use.Integer(0);
        tile.result = use.Bytes(1);
        tile.worker = use.Text(2);
        tile.acceptedMs = use.Integer(3);
        RAYFARM_RETURN_IF_ERROR(visit(tile));
    }
}

Expected<BlobPut> JobStore::PutBlob(std::string_view bytes) {
    BlobPut put{BlobHash(bytes), false};  // hashed before the lock: blobs can be large
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->insertBlob);
    use.BindText(1, put.hash).Bind(2, static_cast<long long>(bytes.size())).BindBytes(3, bytes);
    RAYFARM_RETURN_IF_ERROR(use.Run("store a blob"));
    put.stored = impl_->connection.Changes() > 0;
    return put;
}

Expected<std::optional<std::string>> JobStore::GetBlob(std::string_view hash) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectBlob);
    use.BindText(1, hash);
    Expected<bool> row = use.Step("read a blob");
    if (!row) return row.status();
    if (!*row) return std::optional<std::string>();
    return std::optional<std::string>(use.Bytes(0));
}

Expected<std::vector<std::string>> JobStore::MissingBlobs(std::span<const std::string> hashes) {
    std::lock_guard guard(impl_->mutex);
    std::vector<std::string> missing;
    for (const std::string& hash : hashes) {
        Expected<bool> stored = impl_->BlobStored(hash);
        if (!stored) return stored.status();
        if (!*stored) missing.push_back(hash);
    }
    return missing;
}

Expected<int64_t> JobStore::BlobCount() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->countBlobs);
    Expected<bool> row = use.Step("count blobs");
    if (!row) return row.status();
    return int64_t(use.Integer(0));
}

}  // namespace rayfarm::service
