#!/usr/bin/env bash
# Side-by-side throughput of the same impact scene in Talus, Yade and LIGGGHTS.
#
#   deploy/bench/peers.sh [--engine PATH] [--steps N] [--dir DIR] [--repeat K] [--twist-ref]
#
#   --engine PATH  talus-engine binary (default: build/engine/talus-engine, or $BUILD_DIR/...)
#   --steps N      steps of the timed impact phase (default: the scene's own "steps")
#   --dir DIR      where the scene is exported (grains.txt + scene.json). Without --dir a
#                  fresh temporary directory is used. If the engine is missing or its
#                  export fails, an existing DIR given with --dir is used as it is.
#   --repeat K     run every configuration K times and keep its best throughput (default 1;
#                  on a small shared machine 2-thread figures are noisy)
#   --twist-ref    also run Yade (1 thread) without the twisting moment, the one part of
#                  MODEL.md that LIGGGHTS 3.8 cannot have: the reference its trajectory should
#                  match (printed under the trajectory check; not a throughput row)
#
# Runs, in order: `$ENGINE bench --export DIR [--steps N]`; our engine with --threads 1 and 2
# (`$ENGINE bench --threads T [--steps N]`, parsing its `result threads=T
# particle_steps_per_s=X wall_s=Y ... boulder_z=Z boulder_vz=V` line), then the same with
# --no-twisting (`talus-notw`: the law LIGGGHTS can run, its throughput and trajectory peer); Yade with 1 and 2 OpenMP threads
# (yade_impact.py); LIGGGHTS with 1 and 2 MPI ranks (liggghts_impact.py). A missing tool
# (engine, yade, liggghts, mpirun) is reported and skipped, never fatal. Ends with a table:
# code, threads/ranks, particle-steps/s, ratio vs talus with 1 thread, and the machine; then
# the trajectory check: every run's boulder z and v_z after the run (1 untimed + N timed steps
# in every code, so the same simulated time), v_z's relative difference to talus with 1
# thread, and PASS/FAIL at 5 % (that the codes ran the same physics, not just the same cost),
# and LIGGGHTS against talus-notw on 1 thread.
# Extra arguments for every engine run can be given in $TALUS_BENCH_ARGS.
# The peers install with: bash deploy/setup.sh yade liggghts openmpi-bin
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
ENGINE="$ROOT/${BUILD_DIR:-build}/engine/talus-engine"
STEPS=""
DIR=""
REPEAT=1
TWIST_REF=0
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --engine) ENGINE="${2:?--engine needs a path}"; shift 2 ;;
    --engine=*) ENGINE="${1#*=}"; shift ;;
    --steps) STEPS="${2:?--steps needs a number}"; shift 2 ;;
    --steps=*) STEPS="${1#*=}"; shift ;;
    --dir) DIR="${2:?--dir needs a directory}"; shift 2 ;;
    --dir=*) DIR="${1#*=}"; shift ;;
    --repeat) REPEAT="${2:?--repeat needs a number}"; shift 2 ;;
    --repeat=*) REPEAT="${1#*=}"; shift ;;
    --twist-ref) TWIST_REF=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "peers.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
if [ -n "$STEPS" ] && ! [[ "$STEPS" =~ ^[1-9][0-9]*$ ]]; then
  echo "peers.sh: --steps must be a positive integer, got '$STEPS'" >&2; exit 2
fi

if ! [[ "$REPEAT" =~ ^[1-9][0-9]*$ ]]; then
  echo "peers.sh: --repeat must be a positive integer, got '$REPEAT'" >&2; exit 2
fi

DIR_GIVEN=0
if [ -n "$DIR" ]; then
  DIR_GIVEN=1
  mkdir -p "$DIR" || { echo "peers.sh: cannot create $DIR" >&2; exit 2; }
else
  DIR="$(mktemp -d "${TMPDIR:-/tmp}/talus-peers.XXXXXX")"
fi
DIR="$(cd "$DIR" && pwd)"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/talus-peers-work.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
# shellcheck disable=SC2206
EXTRA=(${TALUS_BENCH_ARGS:-})
STEPS_ARGS=()
[ -n "$STEPS" ] && STEPS_ARGS=(--steps "$STEPS")

ROWS=()      # "code|par|pss|note|boulder_z|boulder_vz"
VZ_TOL=0.05  # trajectory check: |v_z - v_z(talus 1 thread)| <= 5 % of |v_z(talus 1 thread)|
NOTES=()
NOTWIST=""   # the yade --no-twisting line (--twist-ref)
note() { NOTES+=("$1"); echo "peers.sh: $1" >&2; }
field() { # field NAME LINE -> value of NAME=... in LINE
  sed -n "s/.*[[:space:]]$1=\([^[:space:]]*\).*/\1/p; s/^$1=\([^[:space:]]*\).*/\1/p" <<<"$2" | head -n1
}
better() { # better LINE_A LINE_B -> the line with the higher particle_steps_per_s
  if [ -z "$1" ]; then echo "$2"; return; fi
  if [ -z "$2" ]; then echo "$1"; return; fi
  if awk -v a="$(field particle_steps_per_s "$1")" -v b="$(field particle_steps_per_s "$2")" \
      'BEGIN{ exit !(b+0 > a+0) }'; then echo "$2"; else echo "$1"; fi
}

best_run() { # best_run LABEL PATTERN ERRFILE CMD... -> the best of REPEAT runs' result lines
  # (the last line matching PATTERN on CMD's stdout, by particle_steps_per_s); each run's line
  # and any failure go to stderr; nothing on stdout when the first run fails (the caller notes it:
  # this runs in a subshell).
  local label="$1" pattern="$2" err="$3" best="" out rc line k
  shift 3
  for ((k = 1; k <= REPEAT; k++)); do
    echo "== $label: $*" >&2
    out="$("$@" 2>"$err")"
    rc=$?
    line="$(grep -E "$pattern" <<<"$out" | tail -n1)"
    if [ $rc -ne 0 ] || [ -z "$line" ]; then
      echo "peers.sh: $label failed (exit $rc) or printed no result line" >&2
      tail -n 8 "$err" | sed 's/^/    /' >&2
      break
    fi
    echo "$line" >&2
    best="$(better "$best" "$line")"
  done
  [ -n "$best" ] && echo "$best"
  return 0
}

# ---- 1. export the scene ----------------------------------------------------------------
HAVE_ENGINE=0
if [ -x "$ENGINE" ]; then
  HAVE_ENGINE=1
  echo "== export: $ENGINE bench --export $DIR ${STEPS_ARGS[*]} ${EXTRA[*]}" >&2
  if ! "$ENGINE" bench --export "$DIR" "${STEPS_ARGS[@]}" "${EXTRA[@]}" >"$WORK/export.log" 2>&1; then
    note "engine export failed (exit $?); its output:"
    sed 's/^/    /' "$WORK/export.log" >&2
  fi
else
  note "talus engine not found at $ENGINE (build it, or pass --engine PATH)"
fi
if [ ! -s "$DIR/grains.txt" ] || [ ! -s "$DIR/scene.json" ]; then
  if [ "$DIR_GIVEN" -eq 1 ]; then
    note "no scene in $DIR (grains.txt + scene.json missing): nothing to compare"
  else
    note "no scene exported and no --dir given: pass --dir DIR holding grains.txt + scene.json"
  fi
  exit 1
fi
if [ "$HAVE_ENGINE" -eq 0 ]; then
  note "using the existing scene in $DIR"
fi
NGRAINS=$(grep -c '[0-9]' "$DIR/grains.txt")
SCENE_STEPS=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["steps"])' "$DIR/scene.json" 2>/dev/null || echo "?")
RUN_STEPS="${STEPS:-$SCENE_STEPS}"
echo "== scene: $DIR ($NGRAINS grains, $RUN_STEPS steps)" >&2

# ---- 2. our engine ------------------------------------------------------------------------
# Twice: the whole contact law (`talus`) and without its twisting moment (`talus-notw`,
# `bench --no-twisting`), the law LIGGGHTS 3.8 can run: the fair throughput comparison with
# LIGGGHTS, and its trajectory reference.
if [ "$HAVE_ENGINE" -eq 1 ]; then
  for variant in talus talus-notw; do
    VARGS=()
    [ "$variant" = talus-notw ] && VARGS=(--no-twisting)
    for T in 1 2; do
      line="$(best_run "$variant --threads $T" '^result .*particle_steps_per_s=' "$WORK/$variant$T.err" \
        "$ENGINE" bench --threads "$T" "${VARGS[@]}" "${STEPS_ARGS[@]}" "${EXTRA[@]}")"
      [ -z "$line" ] && { note "$variant --threads $T failed (above)"; continue; }
      ROWS+=("$variant|threads=$(field threads "$line")|$(field particle_steps_per_s "$line")|wall_s=$(field wall_s "$line")|$(field boulder_z "$line")|$(field boulder_vz "$line")")
    done
  done
else
  note "talus skipped (no engine)"
fi

# ---- 3. Yade ------------------------------------------------------------------------------
if command -v yade >/dev/null 2>&1; then
  for T in 1 2; do
    # Yade writes its banner and server notes on stdout: keep only our line.
    line="$(best_run "yade -j $T" '^peer=yade ' "$WORK/yade$T.err" \
      env -C "$WORK" yade -n -j "$T" -x "$HERE/yade_impact.py" "$DIR" ${STEPS:+"$STEPS"})"
    [ -z "$line" ] && { note "yade -j $T failed (above)"; continue; }
    ROWS+=("yade|threads=$(field threads "$line")|$(field particle_steps_per_s "$line")|contacts=$(field contacts "$line")|$(field boulder_z "$line")|$(field boulder_vz "$line")")
  done
  if [ "$TWIST_REF" -eq 1 ]; then
    echo "== yade: yade -n -j 1 -x $HERE/yade_impact.py $DIR ${STEPS} --no-twisting" >&2
    out="$(cd "$WORK" && yade -n -j 1 -x "$HERE/yade_impact.py" "$DIR" ${STEPS:+"$STEPS"} --no-twisting 2>"$WORK/yade-notwist.err")"
    rc=$?
    NOTWIST="$(grep '^peer=yade ' <<<"$out" | tail -n1)"
    if [ $rc -ne 0 ] || [ -z "$NOTWIST" ]; then
      note "yade --no-twisting failed (exit $rc)"
      tail -n 8 "$WORK/yade-notwist.err" | sed 's/^/    /' >&2
      NOTWIST=""
    else
      echo "$NOTWIST"
    fi
  fi
else
  note "yade not installed: skipped (bash deploy/setup.sh yade)"
fi

# ---- 4. LIGGGHTS --------------------------------------------------------------------------
if command -v liggghts >/dev/null 2>&1; then
  RANKS="1"
  if command -v mpirun >/dev/null 2>&1; then RANKS="1,2"; else note "mpirun not found: LIGGGHTS with 2 ranks skipped"; fi
  declare -A LBEST=()
  for ((k = 1; k <= REPEAT; k++)); do
    echo "== liggghts: python3 $HERE/liggghts_impact.py $DIR --ranks $RANKS ${STEPS_ARGS[*]}" >&2
    out="$(python3 "$HERE/liggghts_impact.py" "$DIR" --ranks "$RANKS" --work "$WORK/liggghts" "${STEPS_ARGS[@]}" 2>"$WORK/liggghts.err")"
    rc=$?
    [ $rc -ne 0 ] && { note "liggghts_impact.py exited $rc"; tail -n 12 "$WORK/liggghts.err" | sed 's/^/    /' >&2; }
    while IFS= read -r line; do
      case "$line" in
        "peer=liggghts ranks="*particle_steps_per_s=*)
          echo "$line"
          R="$(field ranks "$line")"
          LBEST[$R]="$(better "${LBEST[$R]:-}" "$line")" ;;
        "peer=liggghts"*) [ "$k" -eq 1 ] && note "${line#peer=}" ;;
      esac
    done <<<"$out"
    [ $rc -ne 0 ] && break
  done
  for R in $(printf '%s\n' "${!LBEST[@]}" | sort -n); do
    line="${LBEST[$R]}"
    ROWS+=("liggghts|ranks=$R|$(field particle_steps_per_s "$line")|contacts=$(field contacts "$line")|$(field boulder_z "$line")|$(field boulder_vz "$line")")
  done
else
  note "liggghts not installed: skipped (bash deploy/setup.sh liggghts openmpi-bin)"
fi

# ---- 5. table -----------------------------------------------------------------------------
BASE=""
for r in "${ROWS[@]}"; do
  IFS='|' read -r code par pss _ <<<"$r"
  [ "$code" = talus ] && [ "$par" = threads=1 ] && BASE="$pss"
done
CPU="$(sed -n 's/^model name[[:space:]]*:[[:space:]]*//p' /proc/cpuinfo 2>/dev/null | head -n1)"
echo
echo "Impact phase throughput, $NGRAINS grains + 1 boulder, $RUN_STEPS steps (scene: $DIR)"
echo "machine: $(uname -m), nproc=$(nproc), cpu: ${CPU:-unknown}"
printf '%-10s %-11s %18s %14s  %s\n' code par particle-steps/s "vs talus-1t" note
for r in "${ROWS[@]}"; do
  IFS='|' read -r code par pss extra _ _ <<<"$r"
  ratio="n/a"
  if [ -n "$BASE" ]; then
    ratio="$(awk -v a="$pss" -v b="$BASE" 'BEGIN{ if (b+0 > 0) printf "%.3f", a/b; else print "n/a" }')"
  fi
  printf '%-10s %-11s %18s %14s  %s\n' "$code" "$par" "$(awk -v a="$pss" 'BEGIN{printf "%.4g", a}')" "$ratio" "$extra"
done
[ ${#ROWS[@]} -eq 0 ] && echo "(no run succeeded)"

# ---- 6. trajectory check ------------------------------------------------------------------
# rel A B -> (A - B)/|B| in %, or n/a when B is missing or |B| < 0.05 (for v_z: the boulder is
# turning round and a relative figure means nothing; run more steps)
rel() { awk -v a="$1" -v b="$2" 'BEGIN{ if (a == "" || b == "" || (b < 0 ? -b : b) < 0.05) print "n/a"; else printf "%+.1f%%", 100 * (a - b) / (b < 0 ? -b : b) }'; }
verdict() { awk -v a="$1" -v b="$2" -v t="$VZ_TOL" 'BEGIN{ if (a == "" || b == "" || (b < 0 ? -b : b) < 0.05) print "n/a"; else { d = (a - b) / (b < 0 ? -b : b); print ((d < 0 ? -d : d) <= t ? "PASS" : "FAIL") } }'; }
REF_VZ=""; REF_Z=""; REF_PAR=""
for par in threads=1 threads=2; do
  for r in "${ROWS[@]}"; do
    IFS='|' read -r code p _ _ z vz <<<"$r"
    if [ -z "$REF_PAR" ] && [ "$code" = talus ] && [ "$p" = "$par" ] && [ -n "$vz" ]; then
      REF_VZ="$vz"; REF_Z="$z"; REF_PAR="$par"
    fi
  done
done
echo
echo "Trajectory check: the boulder after 1 untimed + $RUN_STEPS timed steps (the same simulated time"
echo "in every code); dv_z = (v_z - v_z of talus ${REF_PAR:-?}) / |v_z of talus|, PASS when |dv_z| <= $(awk -v t="$VZ_TOL" 'BEGIN{print 100 * t}') %"
printf '%-10s %-11s %12s %14s %10s %10s  %s\n' code par "z [m]" "v_z [m/s]" "dz" "dv_z" check
for r in "${ROWS[@]}"; do
  IFS='|' read -r code par _ _ z vz <<<"$r"
  check="$(verdict "$vz" "$REF_VZ")"
  [ "$code" = talus ] && [ "$par" = "$REF_PAR" ] && check="(reference)"
  printf '%-10s %-11s %12s %14s %10s %10s  %s\n' "$code" "$par" "${z:-n/a}" "${vz:-n/a}" \
    "$(rel "$z" "$REF_Z")" "$(rel "$vz" "$REF_VZ")" "$check"
done
NW_Z=""; NW_VZ=""
for r in "${ROWS[@]}"; do
  IFS='|' read -r code par _ _ z vz <<<"$r"
  if [ "$code" = talus-notw ] && [ "$par" = threads=1 ]; then NW_Z="$z"; NW_VZ="$vz"; fi
done
if [ -n "$NOTWIST" ]; then
  z="$(field boulder_z "$NOTWIST")"; vz="$(field boulder_vz "$NOTWIST")"
  printf '%-10s %-11s %12s %14s %10s %10s  %s\n' "yade-notw" threads=1 "$z" "$vz" \
    "$(rel "$z" "$REF_Z")" "$(rel "$vz" "$REF_VZ")" "(twisting off, not a throughput row)"
  if [ -n "$NW_VZ" ]; then
    echo "  yade without twisting vs talus-notw threads=1: dz $(rel "$z" "$NW_Z"), dv_z $(rel "$vz" "$NW_VZ") ($(verdict "$vz" "$NW_VZ"))"
  fi
fi
if [ -n "$NW_VZ" ]; then
  for r in "${ROWS[@]}"; do
    IFS='|' read -r code par _ _ lz lvz <<<"$r"
    [ "$code" = liggghts ] || continue
    echo "  liggghts $par vs talus-notw threads=1 (the same law, no twisting): dz $(rel "$lz" "$NW_Z"), dv_z $(rel "$lvz" "$NW_VZ") ($(verdict "$lvz" "$NW_VZ"))"
  done
fi
if printf '%s\n' "${ROWS[@]}" | grep -q '^liggghts|'; then
  echo "  LIGGGHTS 3.8 has no twisting moment (deploy/bench/README.md): against talus with twisting"
  echo "  its v_z is expected to FAIL; against talus-notw (and Yade without twisting) it should pass."
fi
if [ ${#NOTES[@]} -gt 0 ]; then
  echo "notes:"
  for n in "${NOTES[@]}"; do echo "  - $n"; done
fi
[ ${#ROWS[@]} -gt 0 ]
