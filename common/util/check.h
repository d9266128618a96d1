#pragma once

#include <cstdio>
#include <cstdlib>

// Always-on assertion for programming errors (never for bad input: that returns a Status).
#define RAYFARM_CHECK(cond)                                                               \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            std::abort();                                                                 \
        }                                                                                 \
    } while (false)
