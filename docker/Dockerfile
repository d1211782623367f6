# iapf: the evaluation in a pinned image.
#
#   docker build -f docker/Dockerfile -t iapf:local \
#     --build-arg IAPF_GIT_COMMIT="$(git rev-parse HEAD)" .
#   mkdir -p results && docker run --rm --network none --user "$(id -u):$(id -g)" \
#     -v "$PWD/results:/results" iapf:local
#
# Where no image registry is reachable, `docker/build_local.sh` (`make image`) makes a Debian
# bookworm base with mmdebstrap and passes it as BASE_IMAGE; docs/docker.md says what differs.
#
# Default base: python:3.11-slim on Debian bookworm, pinned by digest. This digest was seen in the
# public Dockerfile of the GitHub repository peiyang-z6/BandStructure_AI_Project (path
# `Dockerfile`, commit 031f26d8efa99aa7b48789a61e4834bcc313d355), and the same digest in a second,
# unrelated public Dockerfile. It was not resolved against the registry here (no registry is
# reachable from the machines that build this project): to move to a newer base, take the digest
# that `docker buildx imagetools inspect python:3.11-slim-bookworm` prints and replace it below.
# Any base works that has Python 3.11 as `python3` with its `venv` module (Debian: python3-venv).
ARG BASE_IMAGE=python:3.11-slim-bookworm@sha256:a36c24f9cbdf4fd0f52d67f0823eeac19c2028c637cecc392d97f980d4fec56b
FROM ${BASE_IMAGE}

# The base, recorded in every result manifest (field base_image).
ARG BASE_IMAGE
# The commit the image was built from, recorded in every result manifest (the image holds no .git).
ARG IAPF_GIT_COMMIT=""

# HOME and MPLCONFIGDIR point at /tmp so that any numeric user (`docker run --user`) can run it.
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    MPLBACKEND=Agg \
    HOME=/tmp \
    MPLCONFIGDIR=/tmp/matplotlib \
    HYPOTHESIS_STORAGE_DIRECTORY=/tmp/hypothesis \
    IAPF_GIT_COMMIT=${IAPF_GIT_COMMIT} \
    IAPF_BASE_IMAGE=${BASE_IMAGE} \
    PATH=/opt/venv/bin:$PATH

WORKDIR /opt/iapf

# Dependencies first (their own layer), in a virtual environment (/opt/venv, first on PATH) so
# that every base installs them the same way (Debian's own python3 refuses a system-wide pip
# install): every file checked against the lock's sha256 hashes, nothing outside the lock
# installed. The lock also holds the build backend (hatchling).
COPY requirements/lock.txt requirements/lock.txt
RUN python3 -m venv /opt/venv \
    && python -m pip install --no-cache-dir --require-hashes --no-deps -r requirements/lock.txt

# The project itself, built by the locked hatchling: no build isolation, no dependency fetched.
# The whole source tree (less .dockerignore) stays in /opt/iapf so the `test` service can run
# the suite, whose tests read the README, the Dockerfile and the lock.
COPY . .
RUN python -m pip install --no-cache-dir --no-deps --no-build-isolation . \
    && python -m pip check \
    && groupadd --gid 10001 iapf \
    && useradd --uid 10001 --gid 10001 --no-create-home --home-dir /tmp --shell /usr/sbin/nologin iapf \
    && mkdir /results \
    && chown 10001:10001 /results

USER 10001:10001
VOLUME ["/results"]

# The README's main job (`make evaluate` runs `iapf evaluate --out results --animate`),
# writing to /results.
CMD ["iapf", "evaluate", "--out", "/results", "--animate"]
