#!/usr/bin/env bash
# What two cores of this machine can give the settle benchmark at most, against what two threads give.
# Each round runs demcal's settle benchmark on one thread alone on core 0, alone on core 1, then twice
# side by side (one run pinned to each core), then once on two threads. Two independent runs never wait
# for each other, so their summed rate over the rate of one run alone is the most two threads could
# reach on this machine at that moment; a shared cache, memory bus or host keeps it under 2.
# Usage: bench/two_core_ceiling.sh   Env: STEPS (30000), REPEATS (3).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v taskset >/dev/null || { echo "taskset not found (util-linux)" >&2; exit 1; }
[[ -x build/demcal ]] || bash scripts/build
steps=${STEPS:-30000}
repeats=${REPEATS:-3}
out=$(mktemp -d)
# settle CORES THREADS NAME: the benchmark pinned to CORES, its result in $out/NAME.json.
settle() {
  taskset -c "$1" build/demcal bench settle --spheres 8000 --steps "$steps" --threads "$2" --json "$out/$3.json" >/dev/null
}
for ((r = 0; r < repeats; r++)); do
  settle 0 1 "solo0-$r"
  settle 1 1 "solo1-$r"
  settle 0 1 "pair0-$r" &
  settle 1 1 "pair1-$r" &
  wait
  settle 0,1 2 "two-$r"
done
python3 - "$out" "$repeats" <<'PY'
import json, statistics, sys
out, repeats = sys.argv[1], int(sys.argv[2])
rate = lambda name, r: json.load(open(f"{out}/{name}-{r}.json"))["sphere_steps_per_s"] / 1e6
ceilings, speed_ups = [], []
for r in range(repeats):
    solo = (rate("solo0", r) + rate("solo1", r)) / 2
    pair = rate("pair0", r) + rate("pair1", r)
    two = rate("two", r)
    ceilings.append(pair / solo)
    speed_ups.append(two / solo)
    print(f"round {r + 1}: alone {rate('solo0', r):.2f} / {rate('solo1', r):.2f} M sphere-steps/s (cores 0 / 1), "
          f"side by side {rate('pair0', r):.2f} + {rate('pair1', r):.2f} = {pair:.2f}, two threads {two:.2f}; "
          f"ceiling {pair / solo:.2f}x, two threads {two / solo:.2f}x")
span = lambda v: f"{statistics.median(v):.2f} ({min(v):.2f}-{max(v):.2f})"
print(f"median (range): ceiling {span(ceilings)}, two threads {span(speed_ups)} the rate of one run alone")
PY
echo "raw outputs in $out" >&2
