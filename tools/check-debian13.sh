#!/usr/bin/env bash
# Checks that freeswing builds and passes its tests on Debian 13 (trixie): copies this tree into
# a trixie chroot and runs the README's set-up path there (`bash tools/setup.sh test`).
# Run as root on a Debian host. Not part of CI (it needs debootstrap and a few GB).
#   CHROOT=/work/chroot-trixie   where the chroot lives (created with debootstrap if missing)
#   KEEP=1                       reuse the chroot's previous build/ and .venv (faster re-check)
set -euo pipefail
cd "$(dirname "$0")/.."
CHROOT=${CHROOT:-/work/chroot-trixie}
DEST=/root/freeswing

if [ ! -x "$CHROOT/usr/bin/apt-get" ]; then
  command -v debootstrap >/dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap; }
  debootstrap --variant=minbase trixie "$CHROOT" http://deb.debian.org/debian
fi
# /proc only for the duration of the check: a chroot left with mounts is unsafe to rm -rf.
if ! mountpoint -q "$CHROOT/proc"; then
  mount -t proc proc "$CHROOT/proc"
  trap 'umount "$CHROOT/proc"' EXIT
fi
cp /etc/resolv.conf "$CHROOT/etc/resolv.conf"
# Trust the same local CAs as the host (its HTTPS egress to PyPI may need them).
if ls /usr/local/share/ca-certificates/*.crt >/dev/null 2>&1; then
  mkdir -p "$CHROOT/usr/local/share/ca-certificates"
  cp /usr/local/share/ca-certificates/*.crt "$CHROOT/usr/local/share/ca-certificates/"
  chroot "$CHROOT" sh -c 'command -v update-ca-certificates >/dev/null || apt-get install -y -qq ca-certificates; update-ca-certificates' >/dev/null
fi

mkdir -p "$CHROOT$DEST"
# build/, .venv and compiled modules stay out of the copy; they are the chroot's own.
rsync -a --delete --exclude=/build/ --exclude=/.venv/ --exclude='*.so' --exclude=.git \
  --exclude=__pycache__ --exclude=/freeswing-demo/ --exclude=/out/ ./ "$CHROOT$DEST/"
if [ "${KEEP:-0}" != 1 ]; then rm -rf "$CHROOT$DEST/build" "$CHROOT$DEST/.venv"; fi

start=$(date +%s)
chroot "$CHROOT" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  LANG=C.UTF-8 nice -n 10 bash -c "cd $DEST && bash tools/setup.sh test"
echo "== Debian 13 check passed in $(( $(date +%s) - start )) s"
