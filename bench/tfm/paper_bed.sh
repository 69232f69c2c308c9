#!/usr/bin/env bash
# Wall and CPU time per simulated second of the paper's 2-bar TFM bed as shipped
# (cases/paper/tfm.toml: 20 x 120 cells, dt = 2e-5 s, 17,313 tracers, dumps, fields and the in-line
# mixing analysis; issue 5 target: at most 60 s wall per simulated second), for one or more
# bedmix binaries run back to back (so that a before/after comparison shares the machine's load).
#
# Usage: bash bench/tfm/paper_bed.sh [binary ...]     (default: build/release/bin/bedmix)
# Environment:
#   SIM_TIME=1       simulated time of each run, s (50,000 steps: the target's own measure; a
#                    0.1 s run carries the run's start and its end, the final fits and plots,
#                    ten times over and reads ~10 % high)
#   REPEAT=1         runs per binary
#   THREADS="1"      OMP_NUM_THREADS values to run each binary with (the tracers' threads)
#   EXTRA=""         further arguments for every run, e.g. EXTRA="--set numerics.threads=2" for
#                    the two-fluid solver's own threads (default 1; binaries before this key
#                    existed reject it)
# Prints one line per run: binary, threads, wall s, user s, sys s, wall and CPU s per simulated
# second, and the load average before the run (uptime). The output folders go to a temporary
# directory that is removed afterwards.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
SIM_TIME=${SIM_TIME:-1}
REPEAT=${REPEAT:-1}
THREADS=${THREADS:-"1"}
EXTRA=${EXTRA:-}
if [ "$#" -eq 0 ]; then set -- "$ROOT/build/release/bin/bedmix"; fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

printf "%-40s %7s %8s %8s %6s %12s %12s  %s\n" binary threads wall_s user_s sys_s wall/sim_s cpu/sim_s "load average before"
for r in $(seq "$REPEAT"); do
  for t in $THREADS; do
    for bin in "$@"; do
      load=$(cut -d' ' -f1-3 /proc/loadavg)
      OMP_NUM_THREADS=$t /usr/bin/time -f "%e %U %S" -o "$WORK/time" "$bin" -q run "$ROOT/cases/paper/tfm.toml" \
        --set time.end="$SIM_TIME" $EXTRA --out "$WORK/run" >/dev/null 2>&1
      read -r wall user sys <"$WORK/time"
      awk -v b="$bin" -v t="$t" -v w="$wall" -v u="$user" -v s="$sys" -v T="$SIM_TIME" -v l="$load" \
        'BEGIN { printf "%-40s %7d %8.2f %8.2f %6.2f %12.1f %12.1f  %s\n", b, t, w, u, s, w / T, (u + s) / T, l }'
      rm -rf "$WORK/run"
    done
  done
done
