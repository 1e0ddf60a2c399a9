#!/usr/bin/env bash
# Install what is missing on a Debian 12 machine (as root), idempotently; safe to rerun.
#   tools/install.sh run    YADE (Debian) + the analysis virtualenv (.venv, from requirements.lock)
#   tools/install.sh test   the same + what the tests drive: Chromium (report check), SLURM + munge
set -euo pipefail
cd "$(dirname "$0")/.."
purpose=${1:-run}

debian_packages=(yade python3-venv util-linux)
if [ "$purpose" = test ]; then
    debian_packages+=(chromium chromium-driver slurm-wlm munge)
fi

missing=()
for pkg in "${debian_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "install.sh: installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The analysis side: a virtualenv of Debian's Python, pinned by requirements.lock.
if [ ! -x .venv/bin/python ]; then
    /usr/bin/python3 -m venv .venv
fi
lock_sum=$(sha256sum requirements.lock | cut -d' ' -f1)
if [ "$(cat .venv/.requirements.sha256 2>/dev/null)" != "$lock_sum" ]; then
    echo "install.sh: installing Python packages from requirements.lock into .venv"
    .venv/bin/pip install -q --upgrade pip
    .venv/bin/pip install -q -r requirements.lock
    echo "$lock_sum" > .venv/.requirements.sha256
fi
# The analysis package src/granular (pyproject.toml), editable: the workflow's scripts, the tests and
# the bench import this checkout's code. Reinstalled when the venv's `granular` is another checkout's.
if ! .venv/bin/python -c "import granular, sys; sys.exit(granular.__file__ != '$PWD/src/granular/__init__.py')" 2>/dev/null; then
    echo "install.sh: installing the analysis package (src/granular) into .venv, editable"
    .venv/bin/pip install -q --no-build-isolation --no-deps -e . >/dev/null
fi
