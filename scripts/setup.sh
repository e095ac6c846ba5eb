#!/usr/bin/env bash
# Set up dream-bt on a fresh machine: the system libraries that open3d and graphviz need, a virtual
# environment in .venv, and the project installed into it (editable). Safe to run again: every step
# is skipped when it is already done.
#
#   scripts/setup.sh         the main job's needs
#   scripts/setup.sh --dev   the same, plus the test and lint tools and Ray (the tests use a local Ray)
set -euo pipefail
cd "$(dirname "$0")/.."

extras=""
[ "${1:-}" = "--dev" ] && extras="[dev,ray]"

# open3d needs libusb, libgomp and libGL even without a screen; graphviz's `dot` renders SVG/PNG.
apt_packages="libusb-1.0-0 libgomp1 libgl1 graphviz"
# The live page's browser tests (tests/skills/test_livepage_browser.py) run Debian's headless Chromium.
[ "${1:-}" = "--dev" ] && apt_packages="$apt_packages chromium chromium-driver"
missing=""
for p in $apt_packages; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "setup: installing system packages:$missing" >&2
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $missing >/dev/null
fi

python=${PYTHON:-python3}
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "setup: dream-bt needs Python >= 3.11; $python is $("$python" --version 2>&1). Set PYTHON=/path/to/python3.11." >&2
    exit 2
fi
[ -x .venv/bin/python ] || "$python" -m venv .venv

stamp=".venv/.dream-bt-installed${extras}"
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "setup: installing dream-bt${extras} into .venv" >&2
    .venv/bin/python -m pip install -q --upgrade pip
    # torch is pinned to the CPU build that pip finds on this machine's disk (see README).
    .venv/bin/python -m pip install -q "torch==2.13.0"
    .venv/bin/python -m pip install -q -e ".${extras}"
    touch "$stamp"
fi
