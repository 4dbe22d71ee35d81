// The limits every front end applies: the CLI's flags, the Python functions, the Gymnasium envs
// and the sweep check their arguments against these same numbers, so a value refused in one is
// refused in all (docs/robustness.md, "Limits").
#pragma once

#include <cstddef>
#include <cstdint>

namespace unstuck::limits {

/// Worker threads (0 means every hardware thread): more than this is a mistake, and creating
/// 100,000 threads aborts the process.
inline constexpr int kMaxThreads = 1024;

/// Trials per condition (reproduce, evaluate, benchmark).
inline constexpr long long kMaxTrials = 1'000'000;

/// Step limit of one trial.
inline constexpr long long kMaxSteps = 1'000'000'000'000LL;

/// Steps a trace held in memory may have (Python's run() with trace=True): one row is 16
/// columns of 8 bytes, so 10^7 rows are 1.3 GB. A longer trial runs without a trace (trace=False)
/// or through `unstuck run --trace FILE`, which streams its rows to the file.
inline constexpr long long kMaxTraceSteps = 10'000'000;
inline constexpr std::size_t kTraceRowBytes = 16 * 8;

/// Nesting of a TOML document: tables within tables (dotted keys, [a.b.c] headers, inline
/// tables) and arrays within arrays. A scenario nests 4 deep; toml++ recurses once per level and
/// overflows the stack somewhere past tens of thousands.
inline constexpr int kMaxTomlNesting = 64;

/// Either side of an arena [u]: 10^6 body radii. The strategies' visit grid, the reachability
/// fill and the figures divide the arena into cells; a larger side is a mistyped number.
inline constexpr double kMaxArenaSide = 1e6;

/// Gymnasium vector envs (num_envs) and detector banks (channels): each lane holds a whole
/// forager or detector state, so more than this cannot be allocated on any machine it runs on.
inline constexpr long long kMaxLanes = 1 << 20;
/// Agents times sensors of a detector bank: each holds a sensor's last value and threshold.
inline constexpr long long kMaxBankSensors = 1 << 26;

/// Jobs (variants times seeds) of one sweep run without --yes: more is refused before anything
/// starts, and the count is printed before the first job either way.
inline constexpr long long kMaxSweepJobs = 100'000;

}  // namespace unstuck::limits
