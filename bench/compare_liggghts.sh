#!/usr/bin/env bash
# Runs demcal's settle benchmark and the LIGGGHTS deck of the same set-up one after the other and prints
# both rates, their ratio and both final states (a rate only means something if the beds agree).
# Usage: bench/compare_liggghts.sh [THREADS...]   (default: 1 2)   Env: STEPS (30000), DECK, REPEATS (1).
# With REPEATS > 1 the whole sequence (demcal on each thread count, then LIGGGHTS) runs that many times,
# so that every engine sees the same drifts of a shared machine, and each rate is the median of its runs;
# it also prints the median and range of the ratios taken within each round, and holds those medians to
# the engine's speed targets: TARGET_RATIO (2.0) x LIGGGHTS's rate on one thread and TARGET_SPEED_UP (1.8)
# x demcal's one-thread rate on two threads (needs the thread counts 1 and 2).
# LIGGGHTS_RANKS (default 1) lists the MPI rank counts LIGGGHTS runs on, each in every round: more than one
# rank splits the box into side-by-side slabs across x (processors N 1 1, as demcal's threads split the
# bed), and the script prints LIGGGHTS's own speed-up and demcal's rate against LIGGGHTS's on as many cores.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
deck=${DECK:-$root/../shared/bench/liggghts-settle.in}
steps=${STEPS:-30000}
threads=("$@"); [[ ${#threads[@]} -eq 0 ]] && threads=(1 2)
command -v liggghts >/dev/null || { echo "liggghts not found: DEMCAL_WITH_LIGGGHTS=1 bash scripts/setup" >&2; exit 1; }
read -r -a ranks <<< "${LIGGGHTS_RANKS:-1}"
for n in "${ranks[@]}"; do
  [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "LIGGGHTS_RANKS: '$n' is not a positive rank count" >&2; exit 2; }
  if [[ $n != 1 ]] && ! command -v mpirun >/dev/null; then
    echo "LIGGGHTS_RANKS=$n needs mpirun (Debian's openmpi-bin, a dependency of liggghts)" >&2
    exit 1
  fi
done
[[ -x build/demcal ]] || bash scripts/build
out=$(mktemp -d)
repeats=${REPEATS:-1}
sed "s/^run 30000/run $steps/" "$deck" > "$out/deck.in"
for n in "${ranks[@]}"; do
  [[ $n == 1 ]] || sed "s/^\(atom_style .*\)$/\1\nprocessors $n 1 1/" "$out/deck.in" > "$out/deck-$n.in"
done
for ((r = 0; r < repeats; r++)); do
  build/demcal bench cores --json "$out/cores-$r.json" >/dev/null
  for t in "${threads[@]}"; do
    build/demcal bench settle --spheres 8000 --steps "$steps" --threads "$t" --json "$out/demcal-$t-$r.json" >/dev/null
  done
  ( cd "$out" && OMP_NUM_THREADS=1 liggghts -in deck.in > "liggghts-$r.log" )
  for n in "${ranks[@]}"; do
    [[ $n == 1 ]] && continue
    ( cd "$out" && OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$n" liggghts -in "deck-$n.in" \
        > "liggghts-$n-$r.log" )
  done
done
python3 - "$out" "$steps" "$repeats" "${ranks[*]}" "${threads[@]}" <<'PY'
import json, os, re, statistics, sys
out, steps, repeats, ranks, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4].split(), sys.argv[5:]
round_medians = {}
def spread(rates):
    return "" if len(rates) < 2 else f" (runs {min(rates)/1e6:.3f}-{max(rates)/1e6:.3f})"
def liggghts_run(name):
    """The rate of one LIGGGHTS log and its last thermo line's kinetic energy and centre-of-mass height."""
    log = open(f"{out}/{name}").read()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", log)
    wall, nsteps, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2])
    thermo = [l.split() for l in log.splitlines() if re.match(r"^\s*\d+\s+\d+\s+\S+\s+\S+\s*$", l)]
    return atoms * nsteps / wall, float(thermo[-1][2]), float(thermo[-1][3]) * 1e3, atoms
# One sign of the machine's state in each round: how fast a written line reaches the other core (demcal
# bench cores), which the cross pairs between the threads' blocks pay for.
latencies = [json.load(open(f"{out}/cores-{r}.json"))["one_way_ns"] for r in range(repeats)]
print(f"core-to-core latency (demcal bench cores): {statistics.median(latencies):.0f} ns one way"
      f"{'' if repeats < 2 else f' (rounds {min(latencies):.0f}-{max(latencies):.0f})'}")
lig_runs = [liggghts_run(f"liggghts-{r}.log") for r in range(repeats)]
lig_rates = [x[0] for x in lig_runs]
_, ke, zcm, lig_atoms = lig_runs[-1]
lig_rate = statistics.median(lig_rates)
print(f"LIGGGHTS 3.8 (1 core): {lig_rate/1e6:8.3f} M sphere-steps/s{spread(lig_rates)}  KE {ke:.3e} J  z_cm {zcm:.3f} mm")
lig_rates_on = {"1": lig_rates}
for n in ranks:
    if n == "1":
        continue
    runs = [liggghts_run(f"liggghts-{n}-{r}.log") for r in range(repeats)]
    rates = [x[0] for x in runs]
    lig_rates_on[n] = rates
    dz = 100 * (runs[-1][2] - zcm) / zcm
    speed_ups = [x / o for x, o in zip(rates, lig_rates)]
    print(f"LIGGGHTS 3.8 ({n} cores, processors {n} 1 1): {statistics.median(rates)/1e6:8.3f} M sphere-steps/s"
          f"{spread(rates)}  z_cm {runs[-1][2]:.3f} mm ({dz:+.2f} % vs 1 core)  speed-up vs 1 core "
          f"{statistics.median(speed_ups):.2f} ({min(speed_ups):.2f}-{max(speed_ups):.2f})")
one = None
one_rates = None
demcal_rates = {}
for t in threads:
    runs = [json.load(open(f"{out}/demcal-{t}-{r}.json")) for r in range(repeats)]
    rates = [d["sphere_steps_per_s"] for d in runs]
    demcal_rates[t] = rates
    spheres = runs[-1]["spheres"]
    rate = statistics.median(rates)
    one = one or rate
    one_rates = one_rates or rates
    d = runs[-1]
    same = all(x["final_com_height_mm"] == d["final_com_height_mm"] for x in runs)
    dz = 100 * (d["final_com_height_mm"] - zcm) / zcm
    print(f"demcal   ({t} thread{'s' if t != '1' else ' '}): {rate/1e6:8.3f} M sphere-steps/s{spread(rates)}  "
          f"KE {d['final_kinetic_energy_J']:.3e} J  z_cm {d['final_com_height_mm']:.3f} mm ({dz:+.2f} % vs LIGGGHTS"
          f"{'' if same else ', RUNS DIFFER'})  ratio to LIGGGHTS {rate/lig_rate:5.2f}  speed-up vs 1 thread {rate/one:4.2f}")
    if t != "1":
        # What the step's one meeting of the threads cost: time a thread finished early and waited.
        waits = [100 * x["force_pass_wait_share"] for x in runs]
        span = "" if len(waits) < 2 else f" (runs {min(waits):.1f}-{max(waits):.1f})"
        print(f"    waits at the end of the steps: {statistics.median(waits):.1f} % of the threads' time{span}")
    if repeats > 1:
        # Ratios within each round, whose runs are minutes apart, follow less of the machine's drift
        # than ratios of medians taken over all rounds.
        def rounds(ratios):
            return f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})"
        to_liggghts = [x / l for x, l in zip(rates, lig_rates)]
        speed_ups = [x / o for x, o in zip(rates, one_rates)]
        speed_up = "" if rates is one_rates else f"  speed-up vs 1 thread {rounds(speed_ups)}"
        print(f"    per round: ratio to LIGGGHTS {rounds(to_liggghts)}{speed_up}")
        round_medians[t] = (statistics.median(to_liggghts), statistics.median(speed_ups))
    if t != "1" and t in lig_rates_on:
        same_cores = [x / l for x, l in zip(rates, lig_rates_on[t])]
        print(f"    against LIGGGHTS on {t} cores: {statistics.median(same_cores):.2f}"
              f" ({min(same_cores):.2f}-{max(same_cores):.2f}) per round")
# The parallel cost of each engine in absolute terms: per round, how much longer an N-core step took than
# the one-core step of that round split perfectly N ways. Unlike a speed-up it does not shrink as the
# one-core step gets slower, so it compares the two engines' parallel designs on the same cores; beside it,
# the most the speed-up target allows demcal on two cores.
if threads[0] == "1":
    def cost_us(rates_n, rates_1, n, bodies):
        return [1e6 * bodies * (1 / x - 1 / (n * o)) for x, o in zip(rates_n, rates_1)]
    def summary(costs):
        span = "" if len(costs) < 2 else f" ({min(costs):.1f}-{max(costs):.1f})"
        return f"{statistics.median(costs):.1f} us{span}"
    for t in threads[1:]:
        n = int(t)
        line = f"parallel cost per step on {n} cores: demcal {summary(cost_us(demcal_rates[t], one_rates, n, spheres))}"
        if t in lig_rates_on:
            line += f", LIGGGHTS {summary(cost_us(lig_rates_on[t], lig_rates, n, lig_atoms))}"
        if n == 2:
            allowed = float(os.environ.get("TARGET_SPEED_UP", "1.8"))
            line += (f"; the {allowed:.1f}x target allows demcal "
                     f"{summary([1e6 * spheres / o * (1 / allowed - 1 / 2) for o in one_rates])}")
        print(line)
# The targets, held to the medians of the per-round ratios (a single round on a shared machine can land on
# either side of them).
if threads[0] == "1" and "2" in round_medians:
    target_ratio = float(os.environ.get("TARGET_RATIO", "2.0"))
    target_speed_up = float(os.environ.get("TARGET_SPEED_UP", "1.8"))
    ratio, speed_up = round_medians["1"][0], round_medians["2"][1]
    verdict = lambda value, target: "met" if value >= target else "not met"
    print(f"targets (medians of {repeats} rounds): one thread {ratio:.2f}x LIGGGHTS against {target_ratio:.2f}x, "
          f"{verdict(ratio, target_ratio)}; two threads {speed_up:.2f}x one thread against {target_speed_up:.2f}x, "
          f"{verdict(speed_up, target_speed_up)}")
PY
echo "raw outputs in $out" >&2
