#pragma once
// The quadtrack command line as a function: every subcommand registered on one CLI11 app,
// parsed and run. Exit codes: 0 success, 1 the job ran but failed (no path), 2 bad input or
// usage, 3 an output could not be written (common::OutputError).

namespace quadtrack::apps {

/// Parses argv and runs the chosen subcommand; returns the process exit code.
int runQuadtrack(int argc, char** argv);

}  // namespace quadtrack::apps
