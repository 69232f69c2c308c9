#!/usr/bin/env bash
# `bedmix study --scheduler slurm` against a real single-node Slurm (tests/slurm/single_node.sh:
# Debian's slurm-wlm and munge, not a mock):
#   1. a three-case DEM study is submitted as a job array; task 1 is stopped with `scancel` while
#      its case runs, the other two finish (study_done, status done in study.json);
#   2. the stopped case is left with its checkpoint and status interrupted;
#   3. the same command again submits only that case, which continues from its checkpoint: its
#      dumps are byte for byte those of a straight `bedmix run` of the case;
#   4. `bedmix report` works on the folder.
# Usage: test_slurm_study.sh BEDMIX_BINARY. Needs root (it may install and start Slurm); exits 77,
# which CTest counts as skipped, when not root. Daemons it started are stopped at its end; a Slurm
# that was already running is left running. No step is timed: every wait is for a state (a task
# running, the queue empty), with a generous limit only so that a broken Slurm cannot hang CI.
set -euo pipefail

bedmix=$(readlink -f "$1")
here=$(cd "$(dirname "$0")" && pwd)
slurm="$here/single_node.sh"

if [[ $(id -u) != 0 ]]; then
  echo "test_slurm_study.sh: skipped: needs root to install and start Slurm (tests/slurm/single_node.sh)"
  exit 77
fi

work=$(mktemp -d /tmp/bedmix-slurm-test.XXXXXX)
study=$work/study
started_here=0
bash "$slurm" status >/dev/null 2>&1 || started_here=1
jobs_submitted=()

fail() {
  echo "FAILED: $*" >&2
  exit 1
}

diagnostics() {
  echo "==== diagnostics" >&2
  squeue -t all >&2 || true
  sinfo -N >&2 || true
  for f in "$study"/slurm/*.log "$study"/*/run.log "$study"/*/mix.log; do
    [[ -f $f ]] || continue
    echo "---- $f" >&2
    tail -n 25 "$f" >&2
  done
  [[ -f $study/study.json ]] && { echo "---- $study/study.json" >&2; cat "$study/study.json" >&2; }
  bash "$slurm" logs || true
}

cleanup() {
  local rc=$?
  if ((rc != 0)); then diagnostics; fi
  for j in "${jobs_submitted[@]}"; do scancel "$j" 2>/dev/null || true; done
  if ((started_here)); then bash "$slurm" stop || true; fi
  if ((rc == 0)); then rm -rf "$work"; else echo "test folder kept: $work" >&2; fi
  exit $rc
}
trap cleanup EXIT

bash "$slurm" start
eval "$(bash "$slurm" env)"

# cases/verify/dem_settling.toml with 200 particles settling in a narrow box for 6 s of simulated
# time: some seconds of wall time per case, long enough to be stopped while it runs. The box is
# narrow so that the settled bed is some diameters tall, which the mixing analysis of the dumps
# needs (in a bed one or two particles deep, neighbour_distance is undefined and `bedmix mix`
# stops). output.every is given so that a stopped run continues on the same frame grid.
case_file=$(cd "$here/../.." && pwd)/cases/verify/dem_settling.toml
sets=(--set "domain.upper=[0.004,0.004,0.03]" --set "particles.fill.upper=[0.004,0.004,0.03]"
      --set particles.fill.count=200 --set time.end=6.0 --set output.every=0.5 --set 'output.formats=["lammps"]')
names=("particles.density=900" "particles.density=1000" "particles.density=1100")
study_cmd=("$bedmix" study "$case_file" "${sets[@]}" --vary particles.density=900,1000,1100 --scheduler slurm
           --cpus-per-task 1 --time 00:30:00 --out "$study")

# The job id from the submission's first line: "... to Slurm as job array 12 (tasks 0-2)".
job_of() { sed -n 's/.* as job array \([0-9][0-9]*\) .*/\1/p' "$1" | head -n 1; }

# Waits (up to 10 minutes, a hang guard only) until `condition` succeeds.
wait_until() {
  local what=$1
  shift
  for _ in $(seq 3000); do
    if "$@"; then return 0; fi
    sleep 0.2
  done
  fail "gave up waiting for $what"
}
queue_empty() { [[ -z $(squeue -h -j "$1" -o %i 2>/dev/null) ]]; }
# The case's run has written a row of its log past t = 0 and has not finished.
case_running() {
  local dir=$study/$1
  [[ -f $dir/log.csv && ! -f $dir/study_done ]] || return 1
  awk -F, 'NR > 1 && $1 > 0 { found = 1 } END { exit !found }' "$dir/log.csv"
}
# Case $1 is finished: its marker, its status in study.json, its mixing analysis.
check_finished() {
  [[ -f $study/${names[$1]}/study_done ]] || fail "case ${names[$1]} did not finish"
  [[ $(status_of "$1") == done ]] || fail "study.json gives case $1 the status $(status_of "$1"), not done"
  [[ -f $study/${names[$1]}/mixing_times.csv ]] || fail "case ${names[$1]} has no mixing analysis"
}
status_of() { python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print(m["cases"][int(sys.argv[2])]["status"])' "$study/study.json" "$1"; }

# Runs the study command, submission number $1, which should submit $2 of the three cases; the
# job id in $job.
submit() {
  "${study_cmd[@]}" | tee "$work/submit$1.txt"
  job=$(job_of "$work/submit$1.txt")
  [[ -n $job ]] || fail "submission $1 printed no job id"
  jobs_submitted+=("$job")
  grep -q "submitted $2 of 3 cases" "$work/submit$1.txt" || fail "submission $1 should have submitted $2 of the 3 cases"
}

echo "== 1. submit the study; stop task 1 while its case runs"
submit 1 3
job1=$job
[[ -f $study/slurm/study.sbatch && -f $study/study.json ]] || fail "no batch script or manifest in the study folder"
wait_until "task 1 to run its case" case_running "${names[1]}"
squeue -j "$job1"
scancel "${job1}_1"
wait_until "job $job1 to end" queue_empty "$job1"

echo "== 2. the other cases finished; the stopped one has its checkpoint"
check_finished 0
check_finished 2
[[ ! -f $study/${names[1]}/study_done ]] || fail "case ${names[1]} finished before scancel reached it; the case is too short for this machine"
[[ -f $study/${names[1]}/checkpoint/state.bin ]] || fail "the stopped case left no checkpoint"
[[ $(status_of 1) == interrupted ]] || fail "study.json gives the stopped case the status $(status_of 1), not interrupted"
grep -q "CANCELLED" "$study/slurm/${job1}_1.log" || fail "task 1's log does not show the cancellation"
[[ $(wc -l < "$study/study.csv") == 4 ]] || fail "study.csv should have a header and three rows"

echo "== 3. the same command again continues the stopped case"
submit 2 1
job2=$job
grep -q "(tasks 1)" "$work/submit2.txt" || fail "the second submission should be task 1 only"
wait_until "job $job2 to end" queue_empty "$job2"
for i in 0 1 2; do check_finished $i; done
grep -q "resumed" "$study/slurm/${job2}_1.log" || fail "task 1 of the second job did not resume from the checkpoint"
grep -q "stopped at t = " "$study/${names[1]}/run.log" || fail "the case's run.log does not show the stop"

# The continued case is the case run straight through (DEM resumes bit for bit at equal threads).
OMP_NUM_THREADS=1 "$bedmix" -q run "$case_file" "${sets[@]}" --set particles.density=1000 --out "$work/straight" --no-pictures > /dev/null
for f in "$work"/straight/dump/*.lammpstrj; do
  cmp -s "$f" "$study/${names[1]}/dump/$(basename "$f")" || fail "dump $(basename "$f") of the continued case differs from a straight run's"
done
n_dumps=$(ls "$study/${names[1]}"/dump/*.lammpstrj | wc -l)
[[ $n_dumps == $(ls "$work"/straight/dump/*.lammpstrj | wc -l) ]] || fail "the continued case has $n_dumps dumps, the straight run other"

echo "== 4. bedmix report on the study folder"
"$bedmix" -q report "$study" > "$work/report.txt" 2>&1 || { cat "$work/report.txt"; fail "bedmix report failed"; }
[[ -f $study/report/report.md ]] || fail "no report.md"
for n in "${names[@]}"; do grep -q "| $n | dem | done |" "$study/report/report.md" || fail "report.md does not list $n as done"; done

echo "PASSED: three-case study on Slurm, one task stopped and continued, report written"
