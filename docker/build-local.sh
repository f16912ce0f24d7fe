#!/usr/bin/env bash
# Builds the fenics-granular image where no Docker engine runs and no registry is reachable.
#
#   docker/build-local.sh               build the image
#   docker/build-local.sh -- CMD ...    build, then run CMD while the daemon is up
#                                       (DOCKER_HOST and IMAGE exported to it)
#
# Steps: install docker.io if dockerd is missing; start dockerd in the background if none
# answers (stopped again on exit); make debian:bookworm from a debootstrap root if the
# image is missing; build docker/Dockerfile with --network=host (the daemon has no bridge).
# The build context is the checkout's non-ignored files, so .chroot/ and results/ stay out.
#
# IMAGE (default fenics-granular), DOCKER_STATE (daemon data and log, default .chroot/docker
# in the checkout), DOCKER_EXEC (daemon socket and run state, default /run/fenics-granular-docker),
# DEBIAN_MIRROR. Needs root.
set -euo pipefail
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export IMAGE=${IMAGE:-fenics-granular}
STATE=${DOCKER_STATE:-$REPO/.chroot/docker}
EXEC=${DOCKER_EXEC:-/run/fenics-granular-docker}
MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
[ "${1:-}" = "--" ] && shift
[ "$(id -u)" = 0 ] || [ -n "${DOCKER_HOST:-}" ] || echo "build-local: not root; hoping a daemon answers" >&2

say() { echo "build-local [$((SECONDS))s]: $*"; }

DAEMON_PID=""
stop_daemon() {
  [ -n "$DAEMON_PID" ] || return 0
  say "stopping the dockerd this script started (pid $DAEMON_PID)"
  kill "$DAEMON_PID" 2>/dev/null || true
  for _ in $(seq 60); do kill -0 "$DAEMON_PID" 2>/dev/null || break; sleep 0.5; done
  kill -9 "$DAEMON_PID" 2>/dev/null || true
  umount "$EXEC/netns/default" 2>/dev/null || true  # dockerd's network namespace handle
}
trap stop_daemon EXIT

# 1. A daemon: the caller's, one left by an earlier run of this script, or a new one.
if ! docker info >/dev/null 2>&1; then
  export DOCKER_HOST=unix://$EXEC/docker.sock
  if ! docker info >/dev/null 2>&1; then
    command -v dockerd >/dev/null || { apt-get update -qq; apt-get install -y -qq docker.io >/dev/null; }
    mkdir -p "$STATE/data" "$EXEC"
    say "starting dockerd (log $STATE/dockerd.log)"
    dockerd --storage-driver=overlay2 --iptables=false --bridge=none \
      --data-root="$STATE/data" --exec-root="$EXEC" --pidfile="$EXEC/docker.pid" \
      -H "$DOCKER_HOST" >"$STATE/dockerd.log" 2>&1 &
    DAEMON_PID=$!
    for _ in $(seq 60); do docker info >/dev/null 2>&1 && break; sleep 0.5; done
    docker info >/dev/null 2>&1 || { tail -20 "$STATE/dockerd.log" >&2; exit 1; }
  fi
fi
say "daemon up: $(docker version -f 'server {{.Server.Version}}, client {{.Client.Version}}')"

# 2. The base image, made locally.
if ! docker image inspect debian:bookworm >/dev/null 2>&1; then
  command -v debootstrap >/dev/null || { apt-get update -qq; apt-get install -y -qq debootstrap >/dev/null; }
  mkdir -p "$STATE"
  base=$(mktemp -d "$STATE/bookworm.XXXXXX")
  say "debootstrap bookworm -> debian:bookworm"
  debootstrap --variant=minbase bookworm "$base" "$MIRROR" >/dev/null
  rm -rf "$base"/var/cache/apt/archives/*.deb "$base"/var/lib/apt/lists/*_Packages
  tar -C "$base" -c . | docker import - debian:bookworm >/dev/null
  rm -rf --one-file-system "$base"
fi

# 3. The image, from the non-ignored files of the checkout (tracked or new, not deleted).
context_files() {
  git -C "$REPO" ls-files -z --cached --others --exclude-standard |
    while IFS= read -r -d '' f; do [ -e "$REPO/$f" ] && printf '%s\0' "$f"; done
}
mkdir -p "$STATE"
say "building $IMAGE (log $STATE/build.log)"
if ! tar -C "$REPO" --null -T <(context_files) -c |
     docker build --network=host -t "$IMAGE" -f docker/Dockerfile - >"$STATE/build.log" 2>&1; then
  tail -30 "$STATE/build.log" >&2
  exit 1
fi
say "built $IMAGE ($(docker image inspect -f '{{.Size}}' "$IMAGE" | awk '{printf "%.2f GB", $1/1e9}'))"
# In our own data root, earlier builds left untagged images behind (≈ 2.6 GB each).
[ -z "$DAEMON_PID" ] || docker image prune -f >/dev/null

# 4. Whatever the caller wants done with it.
if [ $# -gt 0 ]; then
  say "running: $*"
  "$@"
fi
say "done"
