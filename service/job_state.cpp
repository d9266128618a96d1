#include "service/job_state.h"

#include <array>
#include <utility>

namespace rayfarm::service {
namespace {

constexpr std::array<std::pair<JobState, std::string_view>, 6> kNames = {{
    {JobState::kQueued, "queued"},
    {JobState::kRunning, "running"},
    {JobState::kPaused, "paused"},
    {JobState::kDone, "done"},
    {JobState::kFailed, "failed"},
    {JobState::kCanceled, "canceled"},
}};

}  // namespace

std::string_view JobStateName(JobState state) {
    for (const auto& [value, name] : kNames) {
        if (value == state) return name;
    }
    return "unknown";
}

std::optional<JobState> ParseJobState(std::string_view name) {
    for (const auto& [value, known] : kNames) {
        if (known == name) return value;
    }
    return std::nullopt;
}

bool AllowedTransition(JobState from, JobState to) {
    using enum JobState;
    switch (to) {
        case kRunning:
            return from == kQueued;
        case kDone:
        case kFailed:
            return from == kRunning;
        case kPaused:
            return from == kQueued || from == kRunning;
        case kQueued:
            return from == kPaused;
        case kCanceled:
            return !IsFinal(from);
    }
    return false;
}

bool IsFinal(JobState state) {
    return state == JobState::kDone || state == JobState::kFailed || state == JobState::kCanceled;
}

bool IsRunnable(JobState state) {
    return state == JobState::kQueued || state == JobState::kRunning;
}

}  // namespace rayfarm::service
