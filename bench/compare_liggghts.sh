#!/usr/bin/env bash
# Runs demcal's settle benchmark and the LIGGGHTS deck of the same set-up one after the other and prints
# both rates, their ratio and both final states (a rate only means something if the beds agree).
# Usage: bench/compare_liggghts.sh [THREADS...]   (default: 1 2)   Env: STEPS (30000), DECK.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
deck=${DECK:-$root/../shared/bench/liggghts-settle.in}
steps=${STEPS:-30000}
threads=("$@"); [[ ${#threads[@]} -eq 0 ]] && threads=(1 2)
command -v liggghts >/dev/null || { echo "liggghts not found: DEMCAL_WITH_LIGGGHTS=1 bash scripts/setup" >&2; exit 1; }
[[ -x build/demcal ]] || bash scripts/build
out=$(mktemp -d)
for t in "${threads[@]}"; do
  build/demcal bench settle --spheres 8000 --steps "$steps" --threads "$t" --json "$out/demcal-$t.json" >/dev/null
done
( cd "$out" && sed "s/^run 30000/run $steps/" "$deck" > deck.in && OMP_NUM_THREADS=1 liggghts -in deck.in > liggghts.log )
python3 - "$out" "$steps" "${threads[@]}" <<'PY'
import json, re, sys
out, steps, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
log = open(f"{out}/liggghts.log").read()
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", log)
wall, nsteps, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2])
thermo = [l.split() for l in log.splitlines() if re.match(r"^\s*\d+\s+\d+\s+\S+\s+\S+\s*$", l)]
ke, zcm = float(thermo[-1][2]), float(thermo[-1][3]) * 1e3
lig_rate = atoms * nsteps / wall
print(f"LIGGGHTS 3.8 (1 core): {lig_rate/1e6:8.3f} M sphere-steps/s  wall {wall:8.2f} s  KE {ke:.3e} J  z_cm {zcm:.3f} mm")
one = None
for t in threads:
    d = json.load(open(f"{out}/demcal-{t}.json"))
    r = d["sphere_steps_per_s"]
    one = one or r
    dz = 100 * (d["final_com_height_mm"] - zcm) / zcm
    print(f"demcal   ({t} thread{'s' if t != '1' else ' '}): {r/1e6:8.3f} M sphere-steps/s  wall {d['wall_s']:8.2f} s  "
          f"KE {d['final_kinetic_energy_J']:.3e} J  z_cm {d['final_com_height_mm']:.3f} mm ({dz:+.2f} % vs LIGGGHTS)  "
          f"ratio to LIGGGHTS {r/lig_rate:5.2f}  speed-up vs 1 thread {r/one:4.2f}")
PY
echo "raw outputs in $out" >&2
