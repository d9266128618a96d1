#include "trade/budget.h"

namespace rayfarm::trade {

bool BudgetAllowsNext(double elapsed, double longest, int repetitions, double budget,
                      size_t measured) {
    return measured == 0 || elapsed + longest * repetitions <= budget;
}

}  // namespace rayfarm::trade
