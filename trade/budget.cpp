#include "trade/budget.h"

#include <algorithm>

namespace rayfarm::trade {

bool BudgetAllowsNext(double elapsed, double longest, int repetitions, double budget,
                      size_t measured) {
    // A short setting repeats until kSteadySeconds (plus the render that crosses it).
    const double steady = std::min(kSteadySeconds + longest, longest * kMostRepetitions);
    return measured == 0 || elapsed + std::max(longest * repetitions, steady) <= budget;
}

bool WantsAnotherRepetition(int done, double total, int minimum) {
    if (done < minimum) return true;
    return done < kMostRepetitions && total < kSteadySeconds;
}

}  // namespace rayfarm::trade
