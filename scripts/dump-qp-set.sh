#!/usr/bin/env bash
# Writes the 36 axis QPs of bench_qp's BM_QpDumped and the QP tests into
# tests/planning/data/qp_dumps: `quadtrack plan SCENARIO --time T --dump-qp` from the
# scenario's start at rest, for three scenarios at four times each (small replan QPs of
# 8-24 variables, stretched ones of 30-38 and long corridors of 48-54). The files are
# committed so that old and new solvers are timed on the same problems; run this again
# only when the QP's formulation changes, and say so in the commit.
# Usage: scripts/dump-qp-set.sh [path/to/quadtrack]
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
quadtrack="${1:-$root/build/bin/quadtrack}"
out="$root/tests/planning/data/qp_dumps"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

declare -A times=(
  [paper_obstacles]="0 5 15 20"
  [paper_open_room]="0 5 15 30"
  [obstacle_course_2ms]="0 2.5 5 12.5"
)
mkdir -p "$out"
rm -f "$out"/*.json
for scenario in paper_obstacles paper_open_room obstacle_course_2ms; do
  for t in ${times[$scenario]}; do
    "$quadtrack" plan "$scenario" --time "$t" --dump-qp "$work/$scenario-$t" > /dev/null
    for axis in x y z; do
      cp "$work/$scenario-$t/qp_$axis.json" "$out/${scenario}_t${t}_${axis}.json"
    done
  done
done
ls "$out" | wc -l
