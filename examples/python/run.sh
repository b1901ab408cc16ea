#!/usr/bin/env bash
# Runs one example in the venv the torch examples share (examples/python/.venv-torch): tlc from
# ./python, then torch, Stable-Baselines3 and Ray RLlib from PyPI, installed once for all three
# (PyPI's torch wheel for Linux pulls the CUDA libraries, several GB).
#   examples/python/run.sh sb3_particle|sb3_foreign|rllib_particle [ARGS...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
name=${1:?give an example: sb3_particle, sb3_foreign or rllib_particle}
shift
case "$name" in
  sb3_particle | sb3_foreign | rllib_particle) ;;
  *) echo "unknown example $name" >&2; exit 2 ;;
esac
venv="$here/.venv-torch"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q torch "stable-baselines3>=2.3" "ray[rllib]>=2.40" "$root/python"
exec "$venv/bin/python" "$here/$name.py" "$@"
