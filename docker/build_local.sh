#!/usr/bin/env bash
# Build the iapf image without an image registry, and run it with no network.
#
#   docker/build_local.sh build            # the image iapf:local            (make image)
#   docker/build_local.sh evaluate OUT     # ... and the main job into OUT   (make image-evaluate)
#   docker/build_local.sh test [ARGS...]   # ... and pytest ARGS inside it (default: the fast lane)
#   docker/build_local.sh run CMD [ARGS]   # ... and any command inside it, confined as below
#   docker/build_local.sh cluster OUT [ARGS]  # ... and `iapf batch ARGS` on a Dask scheduler and
#                                             # two workers in one pod (compose's cluster profile)
#
# The base: with BASE_IMAGE unset, a Debian bookworm root file system made by mmdebstrap
# (python3, python3-venv, ca-certificates from Debian's packages) and imported as
# localhost/iapf-base:bookworm; it is made once and kept in the engine's storage
# (IAPF_BASE_REFRESH=1 makes it again). With BASE_IMAGE set (e.g. the Dockerfile's default,
# where a registry is reachable), that base is used instead. The image records which base it
# was built on (IAPF_BASE_IMAGE, the manifests' base_image).
#
# IAPF_NO_BUILD=1: evaluate and test use the image as it is (built before by `build`).
# The engine: IAPF_ENGINE (podman or docker); default podman where it is installed, else docker.
# Podman reads docker/containers.conf (runc, cgroupfs, no default ulimits) unless CONTAINERS_CONF
# is set. `podman build` uses the host's network and the host's CA bundle (PIP_CERT, else pip's
# `cert` setting), mounted read-only at the same path, to install the locked packages.
#
# Runs: user 10001, no network, a read-only root file system, all capabilities dropped; the only
# writable places are OUT (mounted at /results) and a fresh /tmp that is discarded.
set -euo pipefail
cd "$(dirname "$0")/.."

IMAGE=${IAPF_IMAGE:-iapf:local}
LOCAL_BASE=localhost/iapf-base:bookworm
SUITE=bookworm
UID_IN_IMAGE=10001
name="iapf-run-$$"

die() {
  echo "build_local.sh: $*" >&2
  exit 1
}

pick_engine() {
  if [[ -n "${IAPF_ENGINE:-}" ]]; then
    command -v "$IAPF_ENGINE" >/dev/null || die "IAPF_ENGINE=$IAPF_ENGINE: not on PATH"
    echo "$IAPF_ENGINE"
  elif command -v podman >/dev/null; then
    echo podman
  elif command -v docker >/dev/null && docker info >/dev/null 2>&1; then
    echo docker
  else
    die "no container engine: install podman (Debian: apt-get install podman runc) or docker"
  fi
}

ENGINE=$(pick_engine)
if [[ "$ENGINE" == podman && -z "${CONTAINERS_CONF:-}" ]]; then
  export CONTAINERS_CONF="$PWD/docker/containers.conf"
fi

cleanup() {
  "$ENGINE" rm --force --ignore "$name" >/dev/null 2>&1 || true
  [[ -z "${pod:-}" ]] || podman pod rm --force --ignore "$pod" >/dev/null 2>&1 || true
  [[ -z "${tar_dir:-}" ]] || rm -rf "$tar_dir"
}
trap cleanup EXIT

has_image() { "$ENGINE" image inspect "$1" >/dev/null 2>&1; }
image_id() { "$ENGINE" image inspect --format '{{.Id}}' "$1"; }

# The Debian base, made once. Prints the reference the Dockerfile's FROM gets.
local_base() {
  if [[ "${IAPF_BASE_REFRESH:-0}" == 1 ]] || ! has_image "$LOCAL_BASE"; then
    command -v mmdebstrap >/dev/null \
      || die "mmdebstrap is needed for the local base (Debian: apt-get install mmdebstrap)"
    tar_dir=$(mktemp -d)
    echo "== base: mmdebstrap $SUITE (python3, python3-venv, ca-certificates)" >&2
    mmdebstrap --quiet --variant=apt --include=python3,python3-venv,ca-certificates \
      "$SUITE" "$tar_dir/base.tar" >&2 || die "mmdebstrap failed"
    "$ENGINE" import --quiet "$tar_dir/base.tar" "$LOCAL_BASE" >/dev/null \
      || die "$ENGINE import of the base failed"
    rm -rf "$tar_dir"
    tar_dir=""
  fi
  # The tag with the base's image id: the manifests then say exactly which base it was.
  local id
  id=$(image_id "$LOCAL_BASE")
  id=${id#sha256:}
  "$ENGINE" tag "$LOCAL_BASE" "$LOCAL_BASE-${id:0:12}" >/dev/null
  echo "$LOCAL_BASE-${id:0:12}"
}

ca_bundle() {
  local ca=${PIP_CERT:-}
  if [[ -z "$ca" ]]; then
    ca=$("${PYTHON:-python3}" -m pip config get global.cert 2>/dev/null || true)
  fi
  [[ -z "$ca" || -f "$ca" ]] || die "the CA bundle $ca (PIP_CERT or pip's cert) is not a file"
  echo "$ca"
}

build() {
  if [[ "${IAPF_NO_BUILD:-0}" == 1 ]]; then
    has_image "$IMAGE" || die "IAPF_NO_BUILD=1 but there is no image $IMAGE: build it first"
    return 0
  fi
  local base=${BASE_IMAGE:-}
  [[ -n "$base" ]] || base=$(local_base)
  local commit
  commit=$(git rev-parse HEAD 2>/dev/null || true)
  local old=""
  has_image "$IMAGE" && old=$(image_id "$IMAGE")
  local extra=()
  if [[ "$ENGINE" == podman ]]; then
    extra+=(--network host --force-rm)
    local ca
    ca=$(ca_bundle)
    [[ -z "$ca" ]] || extra+=(--volume "$ca:$ca:ro")
  fi
  echo "== image: $ENGINE build $IMAGE on $base" >&2
  "$ENGINE" build --quiet "${extra[@]}" -f docker/Dockerfile -t "$IMAGE" \
    --build-arg BASE_IMAGE="$base" --build-arg IAPF_GIT_COMMIT="$commit" . >/dev/null \
    || die "$ENGINE build failed (run it without --quiet to see why: see docs/docker.md)"
  # The image it replaces, unless a container still uses it.
  if [[ -n "$old" && "$old" != "$(image_id "$IMAGE")" ]]; then
    "$ENGINE" rmi "$old" >/dev/null 2>&1 || true
  fi
}

# How every container of the image runs: user 10001, read-only root, a throwaway /tmp.
confined=(--user "$UID_IN_IMAGE:$UID_IN_IMAGE" --read-only --tmpfs /tmp:rw,exec,size=2g
  --cap-drop ALL --security-opt no-new-privileges)

# Run the image with no network; extra engine arguments first.
run() {
  "$ENGINE" run --rm --name "$name" --network none "${confined[@]}" "$@"
}

# Make OUT (absolute path printed) writable by the image's user.
writable_out() {
  local out=$1
  mkdir -p "$out"
  out=$(cd "$out" && pwd)
  if [[ "$(id -u)" == 0 ]]; then
    chown "$UID_IN_IMAGE:$UID_IN_IMAGE" "$out"
  elif [[ "$ENGINE" == podman ]]; then
    podman unshare chown "$UID_IN_IMAGE:$UID_IN_IMAGE" "$out"
  else
    [[ -w "$out" ]] && [[ "$(stat -c %u "$out")" == "$UID_IN_IMAGE" ]] \
      || die "$out must belong to uid $UID_IN_IMAGE (sudo chown $UID_IN_IMAGE $out)"
  fi
  echo "$out"
}

evaluate() {
  local out
  out=$(writable_out "$1")
  echo "== run: iapf evaluate in $IMAGE into $out" >&2
  run --volume "$out:/results:rw" "$IMAGE" || die "the main job failed in the image"
}

# The compose file's cluster profile in one pod whose network is loopback only: a Dask
# scheduler, two workers and `iapf batch` on them, writing to OUT/batch.
cluster() {
  [[ "$ENGINE" == podman ]] || die "cluster needs podman (with docker: docker compose, see docs/docker.md)"
  local out
  out=$(writable_out "$1")
  shift
  [[ $# -gt 0 ]] || set -- --random 500 --seed 1
  pod="iapf-cluster-$$"
  podman pod create --name "$pod" --network none >/dev/null || die "podman pod create failed"
  local in_pod=(--detach --pod "$pod" "${confined[@]}")
  podman run "${in_pod[@]}" --name "$pod-scheduler" "$IMAGE" \
    dask scheduler --host 127.0.0.1 --port 8786 --no-dashboard >/dev/null
  local tries=0
  until podman exec "$pod-scheduler" python -c \
    "import socket; socket.create_connection(('127.0.0.1', 8786), 2)" 2>/dev/null; do
    ((++tries < 60)) || die "the Dask scheduler did not start (podman logs $pod-scheduler)"
    sleep 1
  done
  for i in 1 2; do
    podman run "${in_pod[@]}" --name "$pod-worker-$i" "$IMAGE" \
      dask worker tcp://127.0.0.1:8786 --nworkers 1 --nthreads 1 --no-dashboard \
      --local-directory /tmp/dask-worker >/dev/null
  done
  podman exec "$pod-scheduler" python -c "from distributed import Client
with Client('tcp://127.0.0.1:8786', timeout=30) as client:
    client.wait_for_workers(2, timeout=300)" >/dev/null 2>&1 \
    || die "the two Dask workers did not join (podman logs $pod-worker-1)"
  echo "== run: iapf batch $* on the pod's scheduler and two workers, into $out/batch" >&2
  podman run --rm --pod "$pod" "${confined[@]}" --name "$pod-batch" \
    --volume "$out:/results:rw" "$IMAGE" \
    iapf batch --scheduler tcp://127.0.0.1:8786 --out /results/batch "$@" \
    || die "the batch failed on the cluster"
}

case "${1:-}" in
  build)
    build
    ;;
  evaluate)
    [[ $# -eq 2 ]] || die "usage: $0 evaluate OUT"
    build
    evaluate "$2"
    ;;
  test)
    shift
    build
    [[ $# -gt 0 ]] || set -- -m "not slow and not physics" -q
    echo "== run: pytest $* in $IMAGE" >&2
    run "$IMAGE" python -m pytest -p no:cacheprovider "$@" || die "tests failed in the image"
    ;;
  cluster)
    [[ $# -ge 2 ]] || die "usage: $0 cluster OUT [IAPF BATCH ARGS...]"
    shift
    build
    cluster "$@"
    ;;
  run)
    shift
    [[ $# -gt 0 ]] || die "usage: $0 run COMMAND [ARGS...]"
    build
    run "$IMAGE" "$@"
    ;;
  *)
    die "usage: $0 build | evaluate OUT | test [PYTEST ARGS...] | cluster OUT [ARGS...] | run COMMAND [ARGS...]"
    ;;
esac
