#!/usr/bin/env bash
# Runs the settled-bed benchmark (issue 3) in bedmix and in LAMMPS on 1 and 2 cores and prints
# particle-steps per second and the ratios. Installs the Debian package `lammps` if it is missing
# (here only; the tests never need it). Usage: bench/dem/run_lammps_comparison.sh [BUILD_DIR] [STEPS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../../build/release}" && pwd)
steps=${2:-2000}
count=${COUNT:-30000}
work=${WORK:-$build/bench/dem/lammps_comparison}
mkdir -p "$work"
cd "$work"

if ! command -v lmp >/dev/null; then
  echo "installing lammps (Debian package)"
  sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends lammps openmpi-bin >/dev/null
fi

bench="$build/bench/dem/bench_dem_bed"
[[ -x $bench ]] || cmake --build "$build" --target bench_dem_bed
if [[ ! -f bed.csv || ! -f lammps.data ]]; then
  echo "pouring and settling $count spheres (once; cached in $work)"
  "$bench" prepare "$count" bed.csv lammps.data
fi
params=$("$bench" lammps-parameters)

# Each run prints "WALL_RATE CPU_RATE": particle-steps per wall second, and per wall second
# divided by the CPU share the run got (%CPU / 100, as both codes report it): on a machine shared
# with other jobs the second is the fairer one-core figure.
# One-core runs of both codes are pinned to the same CPU (CORE, default the last one): on this
# kind of virtual machine CPU 0 ran the same binary up to 25 % slower than CPU 1 (it takes the
# interrupts), and OMP_PROC_BIND alone put the single bedmix thread there while LAMMPS floated.
core=${CORE:-$(($(nproc) - 1))}
pin() { if [[ $1 -eq 1 ]]; then echo "taskset -c $core"; fi; }
rate_bedmix() {
  # shellcheck disable=SC2046
  OMP_NUM_THREADS=$1 OMP_PROC_BIND=true $(pin "$1") "$bench" run bed.csv "$steps" | tee /dev/stderr |
    sed -E 's/.* ([0-9.e+]+) particle-steps\/s, ([0-9.]+)% CPU.*/\1 \2/' | awk -v np="$1" '{printf "%.6g %.6g\n", $1, $1 / ($2 / 100 / np)}'
}
rate_lammps() {
  local np=$1 log=lammps_$1.log
  if [[ $np -eq 1 ]]; then
    # shellcheck disable=SC2086,SC2046
    $(pin 1) lmp -in "$here/in.bed" -var data lammps.data -var steps "$steps" $params -log "$log" -screen none
  else
    # shellcheck disable=SC2086
    mpirun --allow-run-as-root --oversubscribe -np "$np" lmp -in "$here/in.bed" -var data lammps.data -var steps "$steps" $params -log "$log" -screen none
  fi
  # "Loop time of T on P procs for N steps with M atoms" and "C% CPU use with ..." (the second run
  # is the timed one)
  grep "^Loop time" "$log" | tail -1 >&2
  local cpu; cpu=$(grep "% CPU use" "$log" | tail -1 | sed -E 's/^([0-9.]+)% CPU.*/\1/')
  echo "  LAMMPS $np: ${cpu}% CPU" >&2
  grep "^Loop time" "$log" | tail -1 | awk -v cpu="$cpu" '{r = $12 * $9 / $4; printf "%.6g %.6g\n", r, r / (cpu / 100)}'
}

# Alternate the codes so that both see the same load; REPS pairs per core count.
reps=${REPS:-2}
for np in 1 2; do
  for ((r = 0; r < reps; ++r)); do
    read -r bw bc < <(rate_bedmix "$np")
    read -r lw lc < <(rate_lammps "$np")
    echo "$np $bw $bc $lw $lc" >> results.txt.$$
  done
done
echo
awk -v n="$count" -v s="$steps" '
  { np = $1; if ($3 > bc[np]) { bc[np] = $3 } if ($2 > bw[np]) { bw[np] = $2 } if ($5 > lc[np]) { lc[np] = $5 } if ($4 > lw[np]) { lw[np] = $4 }
    printf "  %d core(s): bedmix %.4g (%.4g per CPU), LAMMPS %.4g (%.4g per CPU), ratio %.2fx (%.2fx per CPU)\n", np, $2, $3, $4, $5, $2 / $4, $3 / $5 }
  END {
    printf "particle-steps per second (%s particles, %s steps, dt 1e-5 s), best of the runs\n", n, s
    printf "  bedmix 1 core  %.4g (per CPU %.4g)\n  bedmix 2 cores %.4g (per CPU %.4g)  scaling %.2fx\n", bw[1], bc[1], bw[2], bc[2], bw[2] / bw[1]
    printf "  LAMMPS 1 core  %.4g (per CPU %.4g)\n  LAMMPS 2 cores %.4g (per CPU %.4g)  scaling %.2fx\n", lw[1], lc[1], lw[2], lc[2], lw[2] / lw[1]
    printf "  bedmix/LAMMPS: 1 core %.2fx (per CPU %.2fx), 2 cores %.2fx\n", bw[1] / lw[1], bc[1] / lc[1], bw[2] / lw[2]
  }' results.txt.$$
rm -f results.txt.$$
echo "machine load (uptime): $(uptime)"
