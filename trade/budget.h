#pragma once

// How the sweep spends its time budget.

#include <cstddef>

namespace rayfarm::trade {

// Whether the sweep may start its next setting after `elapsed` of its `budget` seconds. The
// plan runs in order of cost, so the next setting likely takes at least as long as the
// `longest` measured so far, for each of its `repetitions` (or, when short, for the repeats
// WantsAnotherRepetition asks for): stop before it would overrun. The
// first setting always runs (`measured` 0), so that a study always has a point to report.
bool BudgetAllowsNext(double elapsed, double longest, int repetitions, double budget,
                      size_t measured);

// A cheap setting's single render is too short for the clock to rank it: at 80x60 a 9 ms
// setting and an 11 ms one swap places from run to run. Each setting is rendered at least
// `minimum` times and then again until its renders add up to kSteadySeconds, at most
// kMostRepetitions times in all, so the front is decided by medians, not by noise.
constexpr double kSteadySeconds = 0.25;
constexpr int kMostRepetitions = 25;

// Whether a setting rendered `done` times, taking `total` seconds so far, gets another render.
bool WantsAnotherRepetition(int done, double total, int minimum);

}  // namespace rayfarm::trade
