#!/usr/bin/env bash
# Where each thread's force passes spend their time on the settle benchmark: the cross groups it
# computes first, the walk over its blocks' pairs, the gather with the wall contacts and the advance,
# in seconds and per pair or body. Builds demcal with -DDEMCAL_PHASE_TIMING=ON in build-phases (the
# default build reads no clock for it) and runs the benchmark on each thread count given.
# Usage: bench/phase_breakdown.sh [THREADS...]   (default: 1 2)   Env: STEPS (30000), SPHERES (8000),
# SCENE (settle, or clumps: the clump benchmark, 80000 steps unless STEPS says otherwise).
set -euo pipefail
cd "$(dirname "$0")/.."
threads=("$@"); [[ ${#threads[@]} -eq 0 ]] && threads=(1 2)
scene=${SCENE:-settle}
case $scene in
  settle) scene_args=(settle --spheres "${SPHERES:-8000}" --steps "${STEPS:-30000}") ;;
  clumps) scene_args=(clumps --steps "${STEPS:-80000}") ;;
  *) echo "bench/phase_breakdown.sh: SCENE must be settle or clumps, not '$scene'" >&2; exit 2 ;;
esac
cmake -S . -B build-phases -DCMAKE_BUILD_TYPE=Release -DDEMCAL_PHASE_TIMING=ON >/dev/null
cmake --build build-phases -j"$(nproc)" --target demcal >/dev/null
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for t in "${threads[@]}"; do
  build-phases/demcal bench "${scene_args[@]}" --threads "$t" --json "$out/$t.json" >/dev/null
done
python3 - "$out" "${threads[@]}" <<'PY'
import json, sys
out, threads = sys.argv[1], sys.argv[2:]
print(f"{'threads':>7} {'thread':>6} {'cross s':>8} {'walk s':>8} {'gather+walls s':>14} {'advance s':>9}"
      f" {'ns/cross pair':>13} {'ns/listed pair':>14} {'ns/body advanced':>16} {'wall s':>7} {'list builds s':>13}")
for t in threads:
    d = json.load(open(f"{out}/{t}.json"))
    for p in d["force_pass_phases"][: int(t)]:
        print(f"{t:>7} {p['thread']:>6} {p['cross_s']:8.3f} {p['walk_s']:8.3f} {p['gather_and_walls_s']:14.3f}"
              f" {p['advance_s']:9.3f} {p['cross_ns_per_pair']:13.1f} {p['walk_ns_per_listed_pair']:14.2f}"
              f" {p['advance_ns_per_body']:16.2f} {d['wall_s']:7.2f} {d['list_build_share'] * d['wall_s']:13.2f}")
PY
