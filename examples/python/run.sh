#!/usr/bin/env bash
# Runs one example in its own venv (examples/python/.venv-NAME): tlc from ./python, then the
# example's packages from PyPI (torch and ray are large: PyPI's torch wheel for Linux pulls the
# CUDA libraries, several GB).
#   examples/python/run.sh sb3_particle|sb3_foreign|rllib_particle [ARGS...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
name=${1:?give an example: sb3_particle, sb3_foreign or rllib_particle}
shift
venv="$here/.venv-$name"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
case "$name" in
  sb3_particle | sb3_foreign) deps=("stable-baselines3>=2.3") ;;
  rllib_particle) deps=("ray[rllib]>=2.40" torch) ;;
  *) echo "unknown example $name" >&2; exit 2 ;;
esac
"$venv/bin/pip" install -q "$root/python" "${deps[@]}"
exec "$venv/bin/python" "$here/$name.py" "$@"
