#!/usr/bin/env bash
# Installs vkd3d-shader's HLSL compiler (vkd3d-compiler 2.1), which turns Shader Model 5 HLSL into
# DXBC, for the build-time shader compile of the Direct3D 11 backend on Debian 12.
#
# Debian 12 carries vkd3d 1.2, whose compiler takes no HLSL; Debian's unstable suite carries 2.1,
# built against a newer glibc (2.43) than Debian 12's (2.36). So this script installs nothing
# system-wide: with the apt client and a private state folder it downloads the 2.1 packages and
# the C runtime they were built against from the unstable suite of the archive that this
# machine's own apt sources name, unpacks them into one folder, and writes a wrapper that runs
# the compiler through that folder's own dynamic loader. About 3 MB, seconds.
#
#   bash scripts/install_vkd3d.sh [DIR]     # default DIR: .deps/vkd3d (in the checkout, ignored by git)
#
# Prints the wrapper's path (DIR/vkd3d-compiler) on its last line. Safe to run again: an
# existing wrapper is kept. The unstable suite carries one version at a time; 2.1 is what the
# shaders were written and tested against, and any later version is taken (the Direct3D 11 tests
# would show a change in what it compiles), an earlier one refused (1.x has no SM5 compute).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-.deps/vkd3d}"
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
wrapper="$dir/vkd3d-compiler"
want="2.1"
# "vkd3d shader compiler version 2.1 using ..." -> 2.1; true when at least $want.
recent_enough() {
  local v
  v=$("$1" --version 2>/dev/null | sed -n 's/.*compiler version \([0-9][0-9.]*\).*/\1/p' | head -n 1)
  [ -n "$v" ] && [ "$(printf '%s\n%s\n' "$want" "$v" | sort -V | head -n 1)" = "$want" ]
}
if [ -x "$wrapper" ] && recent_enough "$wrapper"; then
  echo "$wrapper"
  exit 0
fi

# The archive this machine's apt already uses (deb822 .sources or one-line .list entries).
uri=""
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  uri=$(awk '/^URIs:/ { for (i = 2; i <= NF; ++i) if ($i ~ /\/debian\/?$/) { print $i; exit } }' "$f")
  [ -n "$uri" ] && break
done
if [ -z "$uri" ]; then
  uri=$(awk '$1 == "deb" { for (i = 2; i <= NF; ++i) if ($i ~ /^(https?|file):.*\/debian\/?$/) { print $i; exit } }' \
          /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null | head -n 1)
fi
if [ -z "$uri" ]; then
  echo "install_vkd3d.sh: no Debian archive found in /etc/apt/sources.list{,.d}; cannot fetch vkd3d-compiler $want" >&2
  exit 1
fi
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
[ -f "$keyring" ] || { echo "install_vkd3d.sh: $keyring is missing (package debian-archive-keyring)" >&2; exit 1; }

apt_dir="$dir/apt"
rm -rf "$apt_dir" "$dir/root" "$dir/debs"
mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$dir/debs" "$dir/root"
echo "deb [signed-by=$keyring] $uri sid main" > "$apt_dir/sources.list"
opts=(-o "Dir::State=$apt_dir" -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::State::status=/dev/null"
      -o "Dir::Cache=$apt_dir/cache" -o "Dir::Etc::SourceList=$apt_dir/sources.list"
      -o "Dir::Etc::SourceParts=/dev/null" -o "APT::Architecture=amd64" -o "APT::Sandbox::User=root"
      -o "Debug::NoLocking=1" -qq)
apt-get "${opts[@]}" update
# The compiler, its library, and the run-time libraries of the suite they were built against.
packages=(vkd3d-compiler libvkd3d-shader1 libc6 libtinfo6 libgcc-s1)
(cd "$dir/debs" && apt-get "${opts[@]}" download "${packages[@]}")
for deb in "$dir"/debs/*.deb; do dpkg-deb -x "$deb" "$dir/root"; done
lib="$dir/root/usr/lib/x86_64-linux-gnu"
[ -x "$lib/ld-linux-x86-64.so.2" ] && [ -x "$dir/root/usr/bin/vkd3d-compiler" ] || {
  echo "install_vkd3d.sh: the unpacked packages lack the loader or vkd3d-compiler" >&2
  exit 1
}
cat > "$wrapper" <<EOF
#!/bin/sh
# vkd3d-compiler from Debian unstable, through the C runtime it was built against (scripts/install_vkd3d.sh).
exec "$lib/ld-linux-x86-64.so.2" --library-path "$lib" "$dir/root/usr/bin/vkd3d-compiler" "\$@"
EOF
chmod +x "$wrapper"
rm -rf "$apt_dir" "$dir/debs"
version=$("$wrapper" --version)
echo "$version" >&2
recent_enough "$wrapper" || {
  echo "install_vkd3d.sh: need vkd3d-compiler $want or later, the archive gave: $version" >&2
  exit 1
}
echo "$wrapper"
