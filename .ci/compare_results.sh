#!/usr/bin/env bash
# CI step: the image's results against the host's, file by file, as `iapf reproduce
# --compare-only` judges them (identical, or within the tolerance HOST's manifest declares).
# Any other file, a missing file or an extra one fails the step.
#
#   .ci/compare_results.sh HOST IMAGE [IAPF]    # IAPF defaults to .venv/bin/iapf
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 HOST IMAGE [IAPF]" >&2; exit 2; }
host=$1
image=$2
iapf=${3:-.venv/bin/iapf}
status=0
"$iapf" reproduce "$host" --out "$image" --compare-only || status=$?
if [[ $status -ne 0 ]]; then
  echo "compare_results: $image does not reproduce $host (iapf reproduce exit $status)" >&2
  exit 1
fi
echo "compare_results: every file of $image is identical to $host or within its tolerance"
