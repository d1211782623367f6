#!/usr/bin/env bash
# CI step: the hashed lock file installs into a fresh virtual environment and is consistent.
#
#   .ci/lock_check.sh                 # temporary venv, removed afterwards
#   .ci/lock_check.sh --keep DIR      # build the venv in DIR and leave it there
#   .ci/lock_check.sh --test          # ... and run the test suite with it
#
# 1. `pip install --require-hashes --no-deps -r requirements/lock.txt`: every file checked
#    against its sha256; nothing outside the lock is installed.
# 2. The project itself with `--no-deps --no-build-isolation`: built by the locked hatchling,
#    nothing fetched.
# 3. `pip check`: the locked set satisfies every declared requirement.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-$(command -v python3.11 || command -v python3)}
venv=""
run_tests=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --keep) venv=$2; shift 2 ;;
    --test) run_tests=1; shift ;;
    *) echo "usage: $0 [--keep DIR] [--test]" >&2; exit 2 ;;
  esac
done
if [[ -z "$venv" ]]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  venv="$tmp/venv"
fi

start=$SECONDS
"$PYTHON" -c 'import sys; assert sys.version_info[:2] == (3, 11), sys.version' \
  || { echo "lock check: Python 3.11 is required (the lock is for 3.11)" >&2; exit 1; }
"$PYTHON" -m venv --clear "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check \
  --require-hashes --no-deps -r requirements/lock.txt
"$py" -m pip install --quiet --disable-pip-version-check \
  --no-deps --no-build-isolation .
"$py" -m pip check
"$py" -c 'import iapf, numpy, pydantic, yaml, matplotlib, tqdm, dask.distributed; print("lock check: iapf", iapf.__version__, "imports")'
echo "lock check: fresh venv installed from requirements/lock.txt in $((SECONDS - start)) s"

if [[ $run_tests -eq 1 ]]; then
  # The tests read repository files (README, Dockerfile, lock): run them from the checkout;
  # the venv's pytest (not `python -m`) imports the installed package, not the source tree.
  MPLBACKEND=Agg "$venv/bin/pytest" -q -p no:cacheprovider
fi
