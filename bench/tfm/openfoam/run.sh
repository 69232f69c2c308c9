#!/usr/bin/env bash
# Peer comparison of bedmix's two-fluid model against OpenFOAM's twoPhaseEulerFoam (issue 5,
# performance section): the paper's 2-bar bed (cases/paper/tfm.toml) with the closures both codes
# share, run by both for the same simulated time; prints wall and CPU time per simulated second,
# their ratio, and bed height, pressure drop and bubbling of both (compare.py).
#
# Usage: bash bench/tfm/openfoam/run.sh [install]
#   install            only install the Debian package openfoam (v1912) if it is missing
# Environment:
#   SIM_TIME=0.3       simulated time of each run, s (dt is 2e-5 s: 15,000 steps)
#   WORK=build/openfoam-comparison   where the runs are written (replaced)
#   BEDMIX=build/release/bin/bedmix
#   OPENFOAM_SCHEMES=upwind   first-order upwind for the volume fractions too (case/ has Superbee
#                      for them and upwind for the rest, as bedmix's paper case)
#   OPENFOAM_SCHEMES=tutorial  the v1912 fluidisedBed tutorial's schemes (vanLeer, limitedLinear 1)
#   PARALLEL=1         run the two codes at the same time (on a shared machine this halves the
#                      waiting; CPU time stays the figure to compare)
#   SKIP_BEDMIX=1 / SKIP_OPENFOAM=1  reuse an earlier run in WORK (its timing file is kept)
#   BEDMIX_EXTRA="--set numerics.max_outer_iterations=30"  more bedmix case overrides (this one:
#                      converged steps instead of the case file's one pass per step)
# Both codes run on one thread (OMP_NUM_THREADS=1; twoPhaseEulerFoam serial). OpenFOAM starts from
# bedmix's static bed (its t = 0 field, with the seeded random packing variation).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
SIM_TIME=${SIM_TIME:-0.3}
WORK=${WORK:-$ROOT/build/openfoam-comparison}
BEDMIX=${BEDMIX:-$ROOT/build/release/bin/bedmix}

install_openfoam() {
  if command -v twoPhaseEulerFoam >/dev/null 2>&1 && [ -f /usr/share/openfoam/etc/controlDict ]; then return 0; fi
  echo "== installing the Debian package openfoam (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq openfoam
}

install_openfoam
[ "${1:-}" = install ] && exit 0

# The package's etc/bashrc expects a source tree; the binaries need only the etc directory.
export WM_PROJECT_DIR=/usr/share/openfoam
export OMP_NUM_THREADS=1

if [ ! -x "$BEDMIX" ]; then
  echo "== building bedmix (release)"
  (cd "$ROOT" && cmake --preset release >/dev/null && cmake --build --preset release -j2 --target bedmix)
fi

mkdir -p "$WORK"
TIMING="$WORK/timing.json"
echo "== machine: $(nproc --all) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); commit $(cd "$ROOT" && git rev-parse --short HEAD)"
echo "== OpenFOAM $(dpkg-query -W -f='${Version}' openfoam 2>/dev/null || echo '?'); simulated time $SIM_TIME s each"

# time_run NAME LOG CMD...: runs CMD with /usr/bin/time, records wall and CPU (user + sys) seconds.
time_run() {
  local name=$1 log=$2
  shift 2
  echo "   load before: $(uptime | sed 's/.*load average: //')"
  /usr/bin/time -f "%e %U %S" -o "$WORK/$name.time" "$@" >"$log" 2>&1 || { tail -20 "$log"; exit 1; }
  echo "   load after:  $(uptime | sed 's/.*load average: //')"
  read -r wall user sys <"$WORK/$name.time"
  echo "   $name: wall $wall s, CPU $(awk "BEGIN{print $user + $sys}") s"
}

# --- bedmix: the paper case, set to the shared closures --------------------------------------
# kinetic_theory.preset = "gidaspow": Sinclair-Jackson g0, Lun pressure/bulk viscosity/dissipation,
# Gidaspow viscosity/conductivity; drag.model = "gidaspow_1994" (Ergun / Wen-Yu), as OpenFOAM's
# GidaspowErgunWenYu (OpenFOAM v1912 has no Beetstra drag, the case file's). Everything else
# (fluidized start 0.49 over 0.0296 m, no frictional stress, Superbee fractions, e = 0.9,
# no-slip walls, dt, one pass per step) is the case file's. The tracers are advanced on bedmix's
# own thread (tracers.background = false, same results) so that each code has one core.
# shellcheck disable=SC2206
BEDMIX_SETS=(--set kinetic_theory.preset=gidaspow --set drag.model=gidaspow_1994 --set tracers.background=false
  ${BEDMIX_EXTRA:-})
run_bedmix() {
  rm -rf "$WORK/bedmix"
  echo "== bedmix run (cases/paper/tfm.toml, preset gidaspow, drag gidaspow_1994)"
  time_run bedmix "$WORK/bedmix.log" "$BEDMIX" run "$ROOT/cases/paper/tfm.toml" "${BEDMIX_SETS[@]}" \
    --set time.end="$SIM_TIME" --out "$WORK/bedmix"
}

# --- OpenFOAM: the case in this folder, started from bedmix's t = 0 field ---------------------
run_openfoam() {
  rm -rf "$WORK/openfoam" "$WORK/bedmix-t0"
  "$BEDMIX" run "$ROOT/cases/paper/tfm.toml" "${BEDMIX_SETS[@]}" --set time.end=2e-5 --set tracers.count=100 \
    --out "$WORK/bedmix-t0" >"$WORK/bedmix-t0.log" 2>&1 || { tail -20 "$WORK/bedmix-t0.log"; exit 1; }
  cp -r "$HERE/case" "$WORK/openfoam"
  python3 "$HERE/initial_bed.py" "$WORK/bedmix-t0" "$WORK/openfoam"
  sed -i "s/^endTime .*/endTime         $SIM_TIME;/" "$WORK/openfoam/system/controlDict"
  if [ "${OPENFOAM_SCHEMES:-}" = upwind ]; then
    sed -i -E 's/Gauss SuperBee;/Gauss upwind;/' "$WORK/openfoam/system/fvSchemes"
  elif [ "${OPENFOAM_SCHEMES:-}" = tutorial ]; then
    sed -i -E -e 's/Gauss SuperBee;/Gauss vanLeer;/' -e '/,alpha/!s/Gauss upwind;/Gauss limitedLinear 1;/' \
      -e 's/(U\.\*\\\)"[ ]+)Gauss limitedLinear 1;/\1Gauss limitedLinearV 1;/' "$WORK/openfoam/system/fvSchemes"
  fi
  (cd "$WORK/openfoam" && blockMesh >log.blockMesh 2>&1) || { tail -20 "$WORK/openfoam/log.blockMesh"; exit 1; }
  echo "== twoPhaseEulerFoam (bench/tfm/openfoam/case)"
  # nice: the machine is shared; CPU time (the compared figure) does not depend on the priority
  time_run openfoam "$WORK/openfoam/log.twoPhaseEulerFoam" nice -n 10 sh -c "cd '$WORK/openfoam' && exec twoPhaseEulerFoam"
}

if [ -n "${PARALLEL:-}" ]; then
  pids=()
  if [ -z "${SKIP_BEDMIX:-}" ]; then run_bedmix & pids+=($!); fi
  if [ -z "${SKIP_OPENFOAM:-}" ]; then run_openfoam & pids+=($!); fi
  for pid in "${pids[@]}"; do wait "$pid"; done
else
  [ -z "${SKIP_BEDMIX:-}" ] && run_bedmix
  [ -z "${SKIP_OPENFOAM:-}" ] && run_openfoam
fi

read -r bw bu bs <"$WORK/bedmix.time"
read -r ow ou os <"$WORK/openfoam.time"
cat >"$TIMING" <<EOF
{"sim_time": $SIM_TIME,
 "bedmix": {"wall": $bw, "cpu": $(awk "BEGIN{print $bu + $bs}")},
 "openfoam": {"wall": $ow, "cpu": $(awk "BEGIN{print $ou + $os}")},
 "parallel": $([ -n "${PARALLEL:-}" ] && echo true || echo false)}
EOF

echo
python3 "$HERE/compare.py" --bedmix "$WORK/bedmix" --openfoam "$WORK/openfoam" --timing "$TIMING" \
  --json "$WORK/comparison.json" --series ${COMPARE_FROM:+--from "$COMPARE_FROM"} | tee "$WORK/comparison.md"
