#!/usr/bin/env bash
# Build benches/peers/ompl_peer.cpp against Debian's OMPL (libompl-dev, OMPL 1.5) and
# nlohmann-json, installing them with apt-get where they are missing. Prints the binary's path:
# $CARGO_TARGET_DIR/peers/ompl_peer (target/peers/ompl_peer without CARGO_TARGET_DIR). Rebuilds
# only when the source is newer than the binary.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
out="$target/peers/ompl_peer"

# OMPL's pkg-config links Boost's serialization, filesystem and system libraries, whose
# development packages libompl-dev only recommends.
packages=(libompl-dev nlohmann-json3-dev pkg-config libboost-serialization-dev
    libboost-filesystem-dev libboost-system-dev)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "build_ompl_peer: installing ${missing[*]}" >&2
    sudo=""
    [ "$(id -u)" = 0 ] || sudo="sudo"
    install() {
        $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            "${missing[@]}" >&2
    }
    install || { $sudo apt-get update -q >&2 && install; }
fi

if [ ! -x "$out" ] || [ "$here/ompl_peer.cpp" -nt "$out" ]; then
    mkdir -p "$(dirname "$out")"
    echo "build_ompl_peer: compiling against OMPL $(pkg-config --modversion ompl)" >&2
    # -O3 without -march=native: the twin's release build targets the baseline x86-64 too.
    g++ -std=c++17 -O3 -DNDEBUG -o "$out.tmp" "$here/ompl_peer.cpp" \
        $(pkg-config --cflags ompl) $(pkg-config --libs ompl)
    mv "$out.tmp" "$out"
fi
echo "$out"
