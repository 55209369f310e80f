#!/usr/bin/env bash
# Paired comparison of two demcal binaries on the settle benchmark: B's rate over A's, round by round.
#
#   bench/ab.sh A_BINARY B_BINARY [ROUNDS]
#
# THREADS=1 (default): A and B run side by side, each pinned to one core, and swap cores every round;
# the two cores of a machine can differ by several per cent, so only the geometric mean of a swapped
# pair of rounds (printed after every second round) is a ratio of the engines. THREADS=2 or more: A and
# B run one after the other, each on all its threads. Either way both run at the same moment of the
# machine's drift, which a comparison of rates taken minutes apart does not. STEPS (default 30000) and
# SPHERES (default 8000) set the benchmark. Each round also prints both final beds: a change that should
# keep the bits must keep them.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: bench/ab.sh A_BINARY B_BINARY [ROUNDS]" >&2
  exit 2
fi
a=$1 b=$2 rounds=${3:-4}
threads=${THREADS:-1} steps=${STEPS:-30000} spheres=${SPHERES:-8000}
for bin in "$a" "$b"; do
  [[ -x $bin ]] || { echo "bench/ab.sh: $bin is not an executable" >&2; exit 2; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
bench() {  # binary json [cpu]
  local cmd=("$1" bench settle --spheres "$spheres" --steps "$steps" --threads "$threads" --json "$2")
  if [[ -n ${3:-} ]]; then taskset -c "$3" "${cmd[@]}" >/dev/null; else "${cmd[@]}" >/dev/null; fi
}
previous=""
for ((r = 0; r < rounds; r++)); do
  if [[ $threads == 1 ]]; then
    ca=$((r % 2)) cb=$(((r + 1) % 2))
    bench "$a" "$out/a.json" "$ca" &
    bench "$b" "$out/b.json" "$cb" &
    wait
  else
    bench "$a" "$out/a.json"
    bench "$b" "$out/b.json"
  fi
  ratio=$(python3 - "$out/a.json" "$out/b.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
ra, rb = a["sphere_steps_per_s"], b["sphere_steps_per_s"]
same = "same bed" if a["final_com_height_mm"] == b["final_com_height_mm"] else "BEDS DIFFER"
print(f"{rb / ra:.4f} A {ra / 1e6:.2f} M B {rb / 1e6:.2f} M, z_cm A {a['final_com_height_mm']!r} "
      f"B {b['final_com_height_mm']!r} mm ({same})")
EOF
)
  echo "round $((r + 1)): B/A ${ratio}"
  if [[ $threads == 1 ]]; then
    if [[ -n $previous ]]; then
      python3 -c "import math,sys; print(f'  swapped pair: B/A {math.sqrt(float(sys.argv[1]) * float(sys.argv[2])):.4f}')" \
        "$previous" "${ratio%% *}"
      previous=""
    else
      previous=${ratio%% *}
    fi
  fi
done
