#!/usr/bin/env bash
# Regenerate requirements/lock.txt: every package of the project (with the dev and cluster
# extras) and of its build backend, pinned with sha256 hashes, for Linux x86_64 and Python 3.11,
# whatever machine runs this script.
#
#   requirements/lock.sh              # re-resolve, keeping current pins where they still fit
#   requirements/lock.sh --upgrade    # move every pin to the newest allowed release
#
# Extra arguments go to `uv pip compile`. The resolver (uv, pinned below) is installed into a
# throwaway virtual environment unless the same version is already on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."

UV_VERSION=0.13.14
PYTHON=${PYTHON:-$(command -v python3.11 || command -v python3)}

uv_bin=$(command -v uv || true)
if [[ -z "$uv_bin" || "$("$uv_bin" --version | cut -d' ' -f2)" != "$UV_VERSION" ]]; then
  tools=$(mktemp -d)
  trap 'rm -rf "$tools"' EXIT
  "$PYTHON" -m venv "$tools/venv"
  "$tools/venv/bin/python" -m pip install --quiet "uv==$UV_VERSION"
  uv_bin="$tools/venv/bin/uv"
fi

# uv reads no pip configuration: the lock is resolved against the public index only, so its
# hashes are those of the published files.
"$uv_bin" pip compile pyproject.toml requirements/build.in \
  --extra dev --extra cluster \
  --generate-hashes \
  --python-version 3.11 \
  --python-platform x86_64-manylinux_2_28 \
  --custom-compile-command "requirements/lock.sh" \
  --output-file requirements/lock.txt \
  --quiet \
  "$@"
echo "wrote requirements/lock.txt ($(grep -c '^[A-Za-z0-9]' requirements/lock.txt) packages)"
