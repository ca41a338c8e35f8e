#!/usr/bin/env bash
# One-time set-up for `make demo` and `make test`: Debian packages, the Rust targets of the cross
# builds and the Python venv. A second run finds everything in place and returns at once (the
# checks are cheap).
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PACKAGES=(libopenblas-dev libgfortran-12-dev libclang1-14 libclang-common-14-dev
              libfontconfig1-dev libfreetype6-dev
              valgrind unzip gcc binutils)
# The browser of the report's replay test (make test-report, tests/report): Debian's chromium,
# driven by Playwright (tests/requirements.txt) without Playwright's own browser download;
# without the recommended packages.
BROWSER_PACKAGES=(chromium)
# The cross builds and their tests (make fmu-cross, make test-platforms; docs/platforms.md): the
# C importer cross-compiled for Windows and Linux aarch64, wine64 and qemu-user to run it there,
# llvm's objcopy, lipo, nm and objdump for every object format. Installed without the
# recommended packages (wine's would add fonts, 32-bit wine and more).
CROSS_PACKAGES=(gcc-mingw-w64-x86-64 gcc-aarch64-linux-gnu libc6-dev-arm64-cross binutils-aarch64-linux-gnu
                wine64 qemu-user-static llvm)
# The Rust standard libraries of the cross targets (scripts/platforms.py's table).
RUST_TARGETS=(aarch64-unknown-linux-gnu x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin)

# Installs the missing ones of the Debian packages named after the apt-get options.
install_debian() {
    local options=() missing=() pkg
    while [ "$1" != "--" ]; do options+=("$1"); shift; done
    shift
    for pkg in "$@"; do
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
    done
    [ ${#missing[@]} -gt 0 ] || return 0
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
    if [ -z "${APT_UPDATED:-}" ]; then "${SUDO[@]}" apt-get update -qq; APT_UPDATED=1; fi
    DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq "${options[@]}" "${missing[@]}" >/dev/null
}
install_debian -- "${DEB_PACKAGES[@]}"
install_debian --no-install-recommends -- "${BROWSER_PACKAGES[@]}"
install_debian --no-install-recommends -- "${CROSS_PACKAGES[@]}"

# A target whose standard library cannot be fetched here is reported, not fatal: make demo and
# the host build do not need it, and make fmu-cross names what is missing before building.
if command -v rustup >/dev/null 2>&1; then
    installed=$(rustup target list --installed)
    for target in "${RUST_TARGETS[@]}"; do
        grep -qx "$target" <<<"$installed" && continue
        echo "setup: rustup target add $target"
        rustup target add "$target" >/dev/null 2>&1 ||
            echo "setup: warning: cannot install the Rust standard library for $target; make fmu-cross will say so" >&2
    done
else
    echo "setup: warning: no rustup: the cross targets (${RUST_TARGETS[*]}) cannot be installed; make fmu-cross will say so" >&2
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

# The cross builds' pinned tools (zig, cargo-zigbuild) in the same venv, with their own stamp.
want=$(sha256sum scripts/cross-requirements.txt | cut -d' ' -f1)
have=$(cat .venv/.cross-requirements.sha256 2>/dev/null || true)
if [ "$want" != "$have" ]; then
    echo "setup: installing the cross-build tools into .venv (scripts/cross-requirements.txt)"
    .venv/bin/pip install -q --disable-pip-version-check -r scripts/cross-requirements.txt
    echo "$want" > .venv/.cross-requirements.sha256
fi
