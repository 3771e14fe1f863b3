// The quadtrack command line (apps/quadtrack_command.hpp). Exit codes: 0 success, 1 the job
// ran but failed (no path), 2 bad input or usage, 3 an output could not be written.

#include "apps/quadtrack_command.hpp"

int main(int argc, char** argv) { return quadtrack::apps::runQuadtrack(argc, argv); }
