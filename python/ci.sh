#!/usr/bin/env bash
# CI of the Python package: a venv (python/.venv, or $TLC_PY_VENV), the package built and
# installed in release mode (maturin develop), the tlc CLI that the tests compare against,
# then pytest. Exits non-zero on any failure. About 3-4 minutes on 2 cores from a cold build.
set -euo pipefail
cd "$(dirname "$0")"
root=$(cd .. && pwd)
venv=${TLC_PY_VENV:-$PWD/.venv}
python=${PYTHON:-python3}

if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/pip" install -q 'maturin>=1.5,<2' 'numpy>=1.23' 'gymnasium>=1.0,<2' 'pytest>=7'
VIRTUAL_ENV="$venv" "$venv/bin/maturin" develop --release --quiet
# The CLI, for the tests that compare the module with `tlc compile/check/train --trace-rewards`.
# Built with the Python crate selected too, so that features unify as in the build above and
# the library is not compiled a second time (only the binary is).
(cd "$root" && cargo build --release --quiet -p tlc -p tlc-python --bins)
TLC_BIN="$root/target/release/tlc" "$venv/bin/python" -m pytest tests -q -p no:cacheprovider
