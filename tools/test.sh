#!/usr/bin/env bash
# Runs every test: formatting and lints (cargo fmt --check, clippy with warnings as
# errors), the Rust core's tests (cargo, release profile: numeric code is too slow
# unoptimised) and the Python package's (pytest + hypothesis, against the installed
# wheel). Fails loudly, including when pytest collects no test (exit 5).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
rm -f python/sfr/_core*.so
.venv/bin/python -m pip install --quiet ".[test]"

echo "== cargo fmt --check, cargo clippy (warnings are errors) =="
cargo fmt --all --check
cargo clippy --release --workspace --all-targets --quiet -- -D warnings

echo "== cargo test (sfr-core) =="
cargo test --release -p sfr-core

echo "== stubtest (python/sfr/_core.pyi against the compiled module) =="
.venv/bin/python -m mypy.stubtest sfr._core --ignore-missing-stub

echo "== doctests (the Examples sections of the installed package's docstrings) =="
.venv/bin/python -m pytest -q -p no:cacheprovider --doctest-modules --pyargs sfr

echo "== pytest =="
set +e
.venv/bin/python -m pytest -q tests "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests: failing" >&2
  exit 1
fi
exit "$rc"
