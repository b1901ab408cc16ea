#!/usr/bin/env bash
# The particle protocol of SPEC 9/10: hierarchical (fixtures/specs/particle.tl) and flat (its
# flat composition, `--flat`), 3 seeds each, 700 iterations (or the config's), evaluation over
# 50 episodes with the deterministic policy. Not run in CI: about 3 minutes a run on 2 cores.
#
#   tools/ppo-repro/run.sh OUT_DIR [CONFIG.toml] [SEEDS...]
#
# Writes OUT_DIR/{hier,flat}-seedN/ (run directories), OUT_DIR/*.log, OUT_DIR/results.md and
# OUT_DIR/learning_curves.png (both variants, pooled over the seeds: the paper's Figure 7).
set -euo pipefail
out=${1:?usage: run.sh OUT_DIR [CONFIG.toml] [SEEDS...]}
# no config: the paper's (the particle world's defaults add guidance since issue 29)
config=${2:-configs/paper-particle.toml}
shift $(( $# >= 2 ? 2 : $# ))
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3)
cd "$(dirname "$0")/../.."
cargo build --release --example ppo_repro --bin tlc
mkdir -p "$out"
cfg_args=()
[ -n "$config" ] && cfg_args=(--config "$config")
{
  echo "# PPO on the particle world"
  echo
  echo "config: ${config:-defaults (Table 1)}; 50 evaluation episodes, deterministic policy"
  echo
  echo "| variant | seed | success | episode length | wall time (s) |"
  echo "|---|---|---|---|---|"
} > "$out/results.md"
for variant in hier flat; do
  flag=()
  [ "$variant" = flat ] && flag=(--flat)
  rates=()
  for seed in "${seeds[@]}"; do
    name="$variant-seed$seed"
    nice target/release/examples/ppo_repro fixtures/specs/particle.tl "$out/$name" \
      "${flag[@]}" "${cfg_args[@]}" --seed "$seed" --every 50 > "$out/$name.log" 2>&1
    summary=$(grep '^{' "$out/$name.log" | tail -1)
    wall=$(sed -n 's/^wall time \([0-9.]*\) s$/\1/p' "$out/$name.log")
    rate=$(python3 -c "import json,sys; print(json.loads(sys.argv[1])['success_rate'])" "$summary")
    len=$(python3 -c "import json,sys; s=json.loads(sys.argv[1]); print(f\"{s['episode_length_mean']:.1f} ± {s['episode_length_std']:.1f}\")" "$summary")
    rates+=("$rate")
    echo "| $variant | $seed | $rate | $len | $wall |" >> "$out/results.md"
  done
  python3 - "$variant" "${rates[@]}" >> "$out/results.md" <<'PY'
import statistics, sys
v, r = sys.argv[1], [float(x) for x in sys.argv[2:]]
sd = statistics.pstdev(r) if len(r) > 1 else 0.0
print(f"| **{v}** | mean | **{statistics.mean(r):.3f} ± {sd:.3f}** | | |")
PY
done
runs=()
for variant in hier flat; do
  for seed in "${seeds[@]}"; do runs+=("$out/$variant-seed$seed"); done
done
target/release/tlc plot --pool "${runs[@]}" -o "$out/learning_curves.png" \
  --title "Particle world: episode length, mean ± std over ${#seeds[@]} seeds"
cat "$out/results.md"
