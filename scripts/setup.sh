#!/usr/bin/env bash
# One-time set-up for `make demo` and `make test`: Debian packages and the Python venv.
# A second run finds everything in place and returns at once (the checks are cheap).
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PACKAGES=(libopenblas-dev libgfortran-12-dev libclang1-14 libclang-common-14-dev
              libfontconfig1-dev libfreetype6-dev
              valgrind unzip gcc binutils)

missing=()
for pkg in "${DEB_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing Debian packages: ${missing[*]}"
    if [ "$(id -u)" -eq 0 ]; then
        SUDO=()
    elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
        SUDO=(sudo -n)
    else
        echo "setup: error: need root or password-less sudo to install: ${missing[*]}" >&2
        echo "setup: install them by hand (apt-get install ${missing[*]}) and run again." >&2
        exit 1
    fi
    "${SUDO[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The venv is rebuilt when tests/requirements.txt changes (its hash is stamped inside the venv).
want=$(sha256sum tests/requirements.txt | cut -d' ' -f1)
have=$(cat .venv/.requirements.sha256 2>/dev/null || true)
if [ "$want" != "$have" ]; then
    echo "setup: creating the Python venv in .venv (pinned versions from tests/requirements.txt)"
    python3 -m venv .venv
    .venv/bin/pip install -q --disable-pip-version-check -r tests/requirements.txt
    echo "$want" > .venv/.requirements.sha256
fi
