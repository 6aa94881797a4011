#!/usr/bin/env bash
# Install what icefrac needs on Debian 12: YADE and Debian's scientific Python
# (YADE's modules are built against Debian's numpy), then icefrac itself.
# Idempotent: packages already present are left alone.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
packages=(yade python3-numpy python3-scipy python3-pyfftw python3-matplotlib
          python3-numba python3-pytest python3-pytest-xdist python3-distributed python3-pip
          python3-setuptools python3-wheel python3-lxml python3-sqlalchemy python3-decorator
          python3-requests)
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install.sh: installing ${missing[*]}"
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi

# ObsPy (the picker's triggers), which Debian 12 does not package: from PyPI, its
# dependencies all from Debian above, so that no pip numpy shadows the one YADE needs.
if ! /usr/bin/python3 -c "import obspy" 2>/dev/null; then
  echo "install.sh: installing obspy"
  $sudo /usr/bin/python3 -m pip install --quiet --no-deps --root-user-action=ignore \
    --break-system-packages "obspy>=1.4"
fi

# The project itself, editable, into Debian's Python (the one YADE runs).
$sudo /usr/bin/python3 -m pip install --quiet --no-deps --no-build-isolation --root-user-action=ignore \
  --break-system-packages -e "$here"
echo "install.sh: icefrac installed for /usr/bin/python3 and yade"
