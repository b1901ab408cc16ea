#!/usr/bin/env bash
# CI of the Python package: a venv (python/.venv, or $TLC_PY_VENV), the package built and
# installed in release mode (maturin develop), the tlc CLI that the tests compare against,
# mypy's stubtest and mypy, then pytest. Exits non-zero on any failure. From a cold build about
# 5.5 CPU-minutes (12 min of wall time on this shared 2-core machine at load 8); warm, a minute.
set -euo pipefail
cd "$(dirname "$0")"
root=$(cd .. && pwd)
venv=${TLC_PY_VENV:-$PWD/.venv}
python=${PYTHON:-python3}

if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/pip" install -q 'maturin>=1.5,<2' 'numpy>=1.23' 'gymnasium>=1.0,<2' 'pytest>=7' 'mypy>=1.10'
VIRTUAL_ENV="$venv" "$venv/bin/maturin" develop --release --quiet
# The CLI, for the tests that compare the module with `tlc compile/check/train --trace-rewards`.
# Built with the Python crate selected too, so that features unify as in the build above and
# the library is not compiled a second time (only the binary is).
(cd "$root" && cargo build --release --quiet -p tlc -p tlc-python --bins)
# The stubs match the extension module, and the package type-checks against them.
"$venv/bin/python" -m mypy.stubtest tlc._tlc
# --strict: every function typed, no Any leaking out of a typed one (issue 27 row 9)
"$venv/bin/python" -m mypy --strict -p tlc --no-incremental
TLC_BIN="${CARGO_TARGET_DIR:-$root/target}/release/tlc" "$venv/bin/python" -m pytest tests -q -rs -p no:cacheprovider
