#!/usr/bin/env bash
# CI step: the image, built here and run with no network (docker/build_local.sh, podman, a
# Debian base made by mmdebstrap), against the host.
#
#   .ci/image.sh install        # podman, runc and mmdebstrap from Debian's packages, if missing
#   .ci/image.sh build          # the image iapf:local (log in artifacts/image/build.log)
#   .ci/image.sh check          # the main job on the host and in the image, compared file by
#                               # file; then the fast test lane inside the image
#
# Results and logs go to artifacts/image/ (emptied first). A failure of any part exits non-zero
# with a line saying which part failed.
set -euo pipefail
cd "$(dirname "$0")/.."
work=artifacts/image

fail() {
  echo "ci image: $*" >&2
  exit 1
}

install() {
  local need=()
  command -v podman >/dev/null || need+=(podman)
  command -v runc >/dev/null || need+=(runc)
  command -v mmdebstrap >/dev/null || need+=(mmdebstrap)
  if ((${#need[@]})); then
    [[ "$(id -u)" == 0 ]] || fail "missing ${need[*]}; install them (apt-get install ${need[*]})"
    echo "ci image: apt-get install ${need[*]}"
    apt-get update -qq || fail "apt-get update failed"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      "${need[@]}" uidmap >/dev/null || fail "apt-get install ${need[*]} failed"
  fi
  podman --version
}

build() {
  mkdir -p "$work"
  local t0=$SECONDS
  if ! bash docker/build_local.sh build >"$work/build.log" 2>&1; then
    tail -n 40 "$work/build.log" >&2
    fail "the image build failed (whole log: $work/build.log)"
  fi
  echo "ci image: built iapf:local in $((SECONDS - t0)) s"
}

check() {
  rm -rf "$work/host" "$work/image"
  mkdir -p "$work"
  local t0=$SECONDS
  # The host's run of the README's main job (what `make evaluate` runs), beside the image's.
  make evaluate OUT="$work/host" >"$work/host.log" 2>&1 &
  local host_pid=$!
  local image_ok=0
  IAPF_NO_BUILD=1 bash docker/build_local.sh evaluate "$work/image" >"$work/image.log" 2>&1 \
    || image_ok=$?
  local host_ok=0
  wait "$host_pid" || host_ok=$?
  if [[ $host_ok -ne 0 ]]; then
    tail -n 20 "$work/host.log" >&2
    fail "the main job failed on the host (log: $work/host.log)"
  fi
  if [[ $image_ok -ne 0 ]]; then
    tail -n 20 "$work/image.log" >&2
    fail "the main job failed in the image (log: $work/image.log)"
  fi
  echo "ci image: the main job ran on the host and in the image in $((SECONDS - t0)) s"
  bash .ci/compare_results.sh "$work/host" "$work/image" || fail "the image's results differ"
  # How a run of the image is confined (user, network, writable places): here it must not skip.
  IAPF_REQUIRE_IMAGE=1 .venv/bin/python -m pytest -q -p no:cacheprovider tests/test_image.py \
    || fail "the image's confinement tests failed"
  t0=$SECONDS
  IAPF_NO_BUILD=1 bash docker/build_local.sh test -m "not slow and not physics" -q \
    || fail "the fast test lane failed inside the image"
  echo "ci image: the fast lane passed inside the image in $((SECONDS - t0)) s"
}

case "${1:-}" in
  install) install ;;
  build) build ;;
  check) check ;;
  *) fail "usage: $0 install | build | check" ;;
esac
