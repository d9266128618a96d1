#pragma once

#include <cstdio>
#include <string>

namespace rayfarm::trade {

// `value` printed with one printf conversion (e.g. "%.6g"); the reports fix their precision so
// that a CSV or plot from two runs differ only where the measurements do.
inline std::string FormatNumber(const char* format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, value);
    return buffer;
}

}  // namespace rayfarm::trade
