#pragma once

#include <optional>
#include <string_view>

namespace rayfarm::service {

// Where a job is in its life. The allowed moves (AllowedTransition):
//
//   queued ──▶ running ──▶ done | failed        (the scheduler)
//   queued | running ──▶ paused ──▶ queued       (pause keeps the finished tiles; resume makes
//                                                 the job runnable again, and the scheduler
//                                                 moves it to running when it deals its tiles)
//   queued | running | paused ──▶ canceled
//
// done, failed and canceled are final: a finished job is never restarted in place (submit it
// again). The names are what the database and the API show.
enum class JobState { kQueued, kRunning, kPaused, kDone, kFailed, kCanceled };

std::string_view JobStateName(JobState state);
// The state named `name` ("queued", ...), or none.
std::optional<JobState> ParseJobState(std::string_view name);

// True for the moves drawn above; false for every other one, a move to the same state included.
bool AllowedTransition(JobState from, JobState to);
// True for done, failed and canceled.
bool IsFinal(JobState state);
// True for queued and running: a job the scheduler may deal tiles of.
bool IsRunnable(JobState state);

}  // namespace rayfarm::service
