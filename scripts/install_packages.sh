#!/usr/bin/env bash
# Installs the Debian packages named on the command line that are not installed yet
# (one `apt-get update`, then one `apt-get install`); does nothing when all are there.
# Usage: scripts/install_packages.sh WHO PACKAGE...   (WHO prefixes the message)
set -euo pipefail
who=$1
shift
missing=()
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -gt 0 ] || exit 0
echo "$who: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update
# force-unsafe-io: dpkg skips an fsync per unpacked file, most of the unpacking time
# on a first install; a machine that loses power meanwhile just runs this again.
$sudo_cmd apt-get install -y --no-install-recommends -o Dpkg::Options::=--force-unsafe-io "${missing[@]}"
