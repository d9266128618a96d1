#pragma once

// How the sweep spends its time budget.

#include <cstddef>

namespace rayfarm::trade {

// Whether the sweep may start its next setting after `elapsed` of its `budget` seconds. The
// plan runs in order of cost, so the next setting likely takes at least as long as the
// `longest` measured so far, for each of its `repetitions`: stop before it would overrun. The
// first setting always runs (`measured` 0), so that a study always has a point to report.
bool BudgetAllowsNext(double elapsed, double longest, int repetitions, double budget,
                      size_t measured);

}  // namespace rayfarm::trade
