#include "service/job_state.h"

#include <gtest/gtest.h>

#include <set>
#include <utility>

namespace rayfarm::service {
namespace {

constexpr JobState kAll[] = {JobState::kQueued, JobState::kPaused, JobState::kRunning,
                             JobState::kDone,   JobState::kFailed, JobState::kCanceled};

TEST(JobState, EveryNameParsesBackAndUnknownNamesDoNot) {
    for (JobState state : kAll) EXPECT_EQ(ParseJobState(JobStateName(state)), state);
    EXPECT_EQ(ParseJobState("Queued"), std::nullopt);
    EXPECT_EQ(ParseJobState(""), std::nullopt);
}

// The whole graph, written out: any move added or lost by accident fails here.
TEST(JobState, ExactlyTheDrawnMovesAreAllowed) {
    using enum JobState;
    const std::set<std::pair<JobState, JobState>> drawn = {
        {kQueued, kRunning},  {kRunning, kDone},     {kRunning, kFailed},
        {kQueued, kPaused},   {kRunning, kPaused},   {kPaused, kQueued},
        {kQueued, kCanceled}, {kRunning, kCanceled}, {kPaused, kCanceled},
    };
    for (JobState from : kAll) {
        for (JobState to : kAll) {
            EXPECT_EQ(AllowedTransition(from, to), drawn.contains({from, to}))
                << JobStateName(from) << " -> " << JobStateName(to);
        }
    }
}

TEST(JobState, FinalStatesLeadNowhere) {
    for (JobState from : kAll) {
        if (!IsFinal(from)) continue;
        for (JobState to : kAll) EXPECT_FALSE(AllowedTransition(from, to));
    }
    EXPECT_TRUE(IsRunnable(JobState::kQueued));
    EXPECT_TRUE(IsRunnable(JobState::kRunning));
    EXPECT_FALSE(IsRunnable(JobState::kPaused));
}

}  // namespace
}  // namespace rayfarm::service
