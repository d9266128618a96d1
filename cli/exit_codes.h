#pragma once

#include <cstdio>
#include <string>

#include "common/util/status.h"

// The exit codes of every rayfarm verb: one table, so a script can tell a typo from a broken
// scene from a full disk from a farm that never came up. `rayfarm --help` prints kExitCodeTable
// and docs/cli.md repeats it; tests/cli/cli_test.cpp holds every verb to it.
namespace rayfarm::cli {

inline constexpr int kExitDone = 0;
// The verb ran and its answer is no: compare's images differ, trade's target is not reached.
inline constexpr int kExitAnswerNo = 1;
// The command line is wrong: an unknown or misspelled flag or verb, a value out of range, a
// file that does not exist, an output that could not be written or encoded, a render too large
// for this machine's memory, a key that exists already. Checked before any work: nothing done.
inline constexpr int kExitUsage = 2;
// An input cannot be read: a scene that does not open or parse, an image compare cannot read.
inline constexpr int kExitInput = 3;
// An output cannot be written: the image, the stats, a converted scene, a key file.
inline constexpr int kExitWrite = 4;
// The farm failed: no worker came, a resume was refused, the coordinator could not listen.
inline constexpr int kExitFarm = 5;
// Ended by a signal N (Ctrl-C, SIGTERM): 128 + N, the shell's convention.
inline constexpr int kExitSignalBase = 128;

inline constexpr const char* kExitCodeTable =
    "Exit codes (every verb):\n"
    "  0        done\n"
    "  1        the answer is no: compare's images differ, trade's --target-psnr is not reached\n"
    "  2        bad command line: unknown flag or verb, bad value, no such file, an output that\n"
    "           cannot be written or encoded, a render too large for this machine's memory,\n"
    "           a key that exists (nothing was done)\n"
    "  3        an input cannot be read: the scene does not open or parse, an image is unreadable\n"
    "  4        an output cannot be written: the image, --stats, a converted scene, a key\n"
    "  5        the farm failed: no worker connected, --resume refused, cannot listen\n"
    "  128+N    ended by signal N (130: Ctrl-C, 143: SIGTERM)\n";

// Says why on stderr, as every verb does ("rayfarm: error: ..."), and returns `exitCode`.
inline int Fail(const std::string& message, int exitCode) {
    std::fprintf(stderr, "rayfarm: error: %s\n", message.c_str());
    return exitCode;
}
inline int Fail(const Status& status, int exitCode) { return Fail(status.message(), exitCode); }

}  // namespace rayfarm::cli
