#!/usr/bin/env bash
# Checks what scripts/package.sh wrote into build/packages/, as a user would meet it:
#
#   bundle      the Pepper bundle unpacked into an otherwise empty root (no libc: only
#               the bundle, /dev, a static busybox for the launcher's shell and a static
#               qemu-i386), earshotd --replay of the bundled sample there, detections checked
#   deb-amd64   the .deb installed with apt (resolving its Depends) into a fresh minimal
#               Debian 12 root (debootstrap), the packaged earshotd replaying the packaged
#               sample, systemd-analyze verify of the installed unit, the user and the
#               enablement checked; then a removal, which must keep the configuration
#               the administrator edited, and a purge, which must leave nothing of the
#               package but the file the administrator added
#   deb-i386    the same for the i386 and arm64 packages, each in a root of its own
#   deb-arm64   architecture (debootstrap --foreign, everything in it, apt and the
#               maintainer scripts included, run under qemu-user through binfmt_misc)
#   deploy      scripts/deploy.sh end to end against an sshd started on the loopback
#               (tests/packaging/deploy_test.sh)
#
#   scripts/check-packages.sh [stage ...]   (default: bundle deb-amd64 deploy)
# Needs root (chroot, mounts). The minimal root is made once, in build/package-check/.
set -euo pipefail
cd "$(dirname "$0")/.."

stages=${*:-bundle deb-amd64 deploy}
packages=build/packages
work=build/package-check
python=/usr/bin/python3
. packaging/version.sh  # version, deb_version
mirror=${EARSHOT_DEBIAN_MIRROR:-http://deb.debian.org/debian}
[ "$(id -u)" -eq 0 ] || { echo "check-packages: needs root (chroot)" >&2; exit 1; }
mkdir -p "$work"
loopback_dds='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/>
</Interfaces><AllowMulticast>false</AllowMulticast></General></Domain></CycloneDDS>'

fail() { echo "check-packages: FAILED: $*" >&2; exit 1; }
need() { [ -e "$1" ] || fail "$1 is missing (run scripts/package.sh first)"; }

mounted=()
registered=()  # binfmt_misc entries this script made (register_qemu)
unmount_all() {
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[$i]}" 2>/dev/null || true; done
  mounted=()
}
cleanup() {
  unmount_all
  local entry
  for entry in "${registered[@]}"; do echo -1 >"$entry" 2>/dev/null || true; done
}
trap cleanup EXIT

mount_dev() {  # root: /dev (and /proc) from the host
  mkdir -p "$1/dev" "$1/proc"
  mount --bind /dev "$1/dev" || fail "cannot bind-mount /dev into $1"
  mounted+=("$1/dev")
  mount -t proc proc "$1/proc" || fail "cannot mount /proc in $1"
  mounted+=("$1/proc")
}

check_bundle() {
  local bundle="$packages/earshot-pepper-$version.tar.gz" root="$work/empty-root"
  need "$bundle"
  echo "=== bundle: $bundle in an empty root"
  rm -rf "$root"
  mkdir -p "$root/bin" "$root/dev"
  tar -xzf "$bundle" -C "$root"
  local top="/earshot-pepper-$version"
  # The launcher is a shell script; busybox (static) provides the shell and its tools.
  cp /bin/busybox "$root/bin/busybox"
  for tool in sh readlink dirname; do ln -s busybox "$root/bin/$tool"; done
  cp /usr/bin/qemu-i386-static "$root/qemu-i386"
  mknod -m 666 "$root/dev/null" c 1 3
  mknod -m 444 "$root/dev/urandom" c 1 9
  # Nothing of a C library may be in the root outside the bundle.
  local stray
  stray=$(find "$root" -name 'libc.so*' -o -name 'ld-linux*' | grep -v "^$root$top/lib/" || true)
  [ -z "$stray" ] || fail "a C library outside the bundle: $stray"
  # DDS on the loopback without multicast: qemu-user lacks IP_MULTICAST_IF (a robot,
  # running natively, has it).
  CYCLONEDDS_URI=$loopback_dds chroot "$root" /bin/sh -c "EARSHOT_BUNDLE_EMULATOR=/qemu-i386 $top/bin/earshotd \
      --config $top/etc/earshotd.toml --replay $top/share/earshot/samples/pepper_one_speaker.wav \
      --pace fast" >"$work/bundle.jsonl" 2>"$work/bundle.err" ||
    { cat "$work/bundle.err" >&2; fail "earshotd of the bundle failed in the empty root"; }
  grep -q "earshotd $version" "$work/bundle.err" || { cat "$work/bundle.err" >&2; fail "no start line"; }
  "$python" tests/packaging/check_detections.py "$work/bundle.jsonl" "bundle in an empty root"
  # Nothing is needed from outside the bundle: every library any bundled ELF file names
  # is in lib/ (so no GLIBC symbol version is asked of the robot's own libc).
  local elf needed missing=()
  for elf in "$root$top"/libexec/* "$root$top"/lib/*; do
    for needed in $(i686-linux-gnu-readelf -d "$elf" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      [ -e "$root$top/lib/$needed" ] || missing+=("${elf##*/} needs $needed")
    done
  done
  [ ${#missing[@]} -eq 0 ] || fail "libraries missing from the bundle: ${missing[*]}"
  # The bundle's unit, as install.sh writes it for a robot with systemd, passes
  # systemd's own check (with the bundle where it was unpacked as the prefix).
  local unit="$work/earshotd-bundle.service"
  sed -e "s|@PREFIX@|$PWD/$root$top|g" -e "s|@USER@|root|g" \
    "$root$top/systemd/earshotd.service.in" >"$unit"
  systemd-analyze verify "$unit" || fail "systemd-analyze verify of the bundle's unit"
  # The newest GLIBC version the bundled libc provides to the binaries.
  local newest
  newest=$(i686-linux-gnu-objdump -T "$root$top/libexec/earshotd" "$root$top/libexec/earshot" |
           grep -o 'GLIBC_[0-9.]*' | sort -Vu | tail -1)
  echo "bundle: newest GLIBC symbol the binaries use: $newest (from the bundled libc)"
}

# The kernel runs a foreign architecture's binaries through the static qemu-user
# (binfmt_misc; F: the interpreter is opened now, so it works inside a chroot too).
# What this registers is unregistered on exit.
register_qemu() {  # arch
  local name magic mask
  case "$1" in
    # ELF headers: 32-bit little-endian, machine 3 (i386) / 64-bit, machine 183 (aarch64).
    i386) name=qemu-i386
          magic='\x7fELF\x01\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x02\x00\x03\x00'
          mask='\xff\xff\xff\xff\xff\xfe\xfe\x00\xff\xff\xff\xff\xff\xff\xff\xff\xfe\xff\xff\xff' ;;
    arm64) name=qemu-aarch64
           magic='\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x02\x00\xb7\x00'
           mask='\xff\xff\xff\xff\xff\xff\xff\x00\xff\xff\xff\xff\xff\xff\xff\xff\xfe\xff\xff\xff' ;;
  esac
  local binfmt=/proc/sys/fs/binfmt_misc
  mountpoint -q "$binfmt" || mount -t binfmt_misc binfmt_misc "$binfmt" ||
    fail "cannot mount binfmt_misc (foreign roots need it)"
  if [ -e "$binfmt/$name" ]; then  # registered already, by the system or an earlier stage
    grep -q '^flags:.*F' "$binfmt/$name" ||
      fail "$binfmt/$name is registered without the F flag: its interpreter cannot be found" \
           "inside a chroot (echo -1 > $binfmt/$name, then run this again)"
    return 0
  fi
  printf '%s' ":$name:M::$magic:$mask:/usr/bin/$name-static:F" >"$binfmt/register" ||
    fail "cannot register $name with binfmt_misc"
  registered+=("$binfmt/$name")
}

# A minimal Debian 12 root of the architecture, made once (debootstrap takes minutes; a
# foreign one configures itself under qemu) and copied for each check.
base_root() {  # arch
  local arch=$1 base="$work/bookworm-minbase-$1"
  if [ ! -e "$base/.complete" ]; then
    echo "=== debootstrap: a minimal Debian 12 $arch root in $base (once)" >&2
    rm -rf "$base"
    local log="$work/debootstrap-$arch.log"
    if [ "$arch" = amd64 ]; then
      debootstrap --variant=minbase bookworm "$base" "$mirror" >"$log" 2>&1 ||
        { tail -20 "$log" >&2; fail "debootstrap (see $log)"; }
    else
      { debootstrap --arch="$arch" --foreign --variant=minbase bookworm "$base" "$mirror" &&
        chroot "$base" /debootstrap/debootstrap --second-stage; } >"$log" 2>&1 ||
        { tail -20 "$log" >&2; fail "debootstrap of a foreign $arch root (see $log)"; }
    fi
    touch "$base/.complete"
  fi
  echo "$base"
}

list_files() {  # root: every path in it, but the mounts, caches and logs
  (cd "$1" && find . -xdev \( -path ./proc -o -path ./dev -o -path ./var/cache -o \
     -path ./var/lib/apt/lists -o -path ./var/log \) -prune -o -print | sort)
}

check_deb() {  # arch
  local arch=$1 deb="earshot_${deb_version}_$1.deb" root="$work/root-$1"
  need "$packages/$deb"
  [ "$arch" = amd64 ] || register_qemu "$arch"
  local base
  base=$(base_root "$arch")
  echo "=== deb-$arch: $deb into a fresh Debian 12 $arch root"
  rm -rf "$root"
  cp -a "$base" "$root"
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  mount_dev "$root"
  [ "$(chroot "$root" dpkg --print-architecture)" = "$arch" ] || fail "the root is not $arch"
  chroot "$root" apt-get update -qq >/dev/null
  cp "$packages/$deb" "$root/tmp/$deb"
  DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get install -y -qq --no-install-recommends \
    "/tmp/$deb" >"$work/apt-$arch.log" 2>&1 ||
    { tail -20 "$work/apt-$arch.log" >&2; fail "apt-get install $deb"; }
  rm "$root/tmp/$deb"

  CYCLONEDDS_URI=$loopback_dds chroot "$root" /usr/sbin/earshotd --config /etc/earshot/earshotd.toml \
    --replay /usr/share/earshot/samples/pepper_one_speaker.wav --pace fast \
    >"$work/deb-$arch.jsonl" 2>"$work/deb-$arch.err" ||
    { cat "$work/deb-$arch.err" >&2; fail "the packaged earshotd ($arch) failed"; }
  "$python" tests/packaging/check_detections.py "$work/deb-$arch.jsonl" "packaged earshotd ($arch)"
  grep -q "tsnn /usr/share/earshot/models/tsnn-gccfb.eshm (int8)" "$work/deb-$arch.err" ||
    fail "the packaged earshotd did not use the packaged model: $(head -3 "$work/deb-$arch.err")"
  chroot "$root" /usr/bin/earshot --version | grep -q "^earshot $version " ||
    fail "earshot --version"
  chroot "$root" systemd-analyze verify /lib/systemd/system/earshotd.service ||
    fail "systemd-analyze verify of the installed unit"
  chroot "$root" getent passwd earshot >/dev/null || fail "no earshot user after install"
  chroot "$root" id -nG earshot | grep -qw audio || fail "the earshot user is not in group audio"
  [ -L "$root/etc/systemd/system/multi-user.target.wants/earshotd.service" ] ||
    fail "earshotd.service is not enabled after install"
  echo "deb-$arch: installed, replayed, unit verified, user and enablement in place"

  # The administrator edits the conffile and adds a file of their own. A removal keeps
  # both (and takes the programs); the purge that follows keeps only their own file.
  echo "CYCLONEDDS_URI=file:///etc/earshot/cyclone.xml" >"$root/etc/earshot/earshotd.env"
  echo "# edited by the administrator" >>"$root/etc/earshot/earshotd.toml"
  DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get remove -y -qq "earshot:$arch" \
    >>"$work/apt-$arch.log" 2>&1 || fail "apt-get remove earshot"
  [ ! -e "$root/usr/sbin/earshotd" ] || fail "earshotd still there after removal"
  tail -1 "$root/etc/earshot/earshotd.toml" | grep -q "edited by the administrator" ||
    fail "the removal lost the administrator's earshotd.toml"
  echo "deb-$arch: removed; the edited earshotd.toml and earshotd.env were kept"
  local installed="$work/files-installed-$arch.txt" purged="$work/files-purged-$arch.txt"
  list_files "$root" >"$installed"
  DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get purge -y -qq "earshot:$arch" \
    >>"$work/apt-$arch.log" 2>&1 || fail "apt-get purge earshot"
  list_files "$root" >"$purged"
  [ "$(chroot "$root" dpkg-query -W -f='${db:Status-Status}' "earshot:$arch" 2>/dev/null || true)" \
    != installed ] || fail "earshot still installed after purge"
  # The purge made nothing new ...
  local new
  new=$(comm -13 "$installed" "$purged")
  [ -z "$new" ] || fail "the purge created: $(echo "$new" | head -5 | tr '\n' ' ')"
  # ... and removed every file the package holds; a folder stays only if another package
  # owns it too (/usr/bin, /lib/systemd/system, ...).
  local path left=()
  while read -r path; do
    [ -e "$root/$path" ] || [ -L "$root/$path" ] || continue
    [ "$path" = etc/earshot ] && continue  # holds the administrator's file: checked below
    [ -d "$root/$path" ] && chroot "$root" dpkg -S "/$path" >/dev/null 2>&1 && continue
    left+=("$path")
  done < <(dpkg-deb -c "$packages/$deb" | awk '{print $6}' | sed 's|^\./||; s|/$||' | grep .)
  [ ${#left[@]} -eq 0 ] || fail "left after purge: ${left[*]}"
  # ... and whatever its maintainer scripts made (enablement links, helper state).
  local traces
  traces=$(grep -i earshot "$purged" | grep -vx './etc/earshot\|./etc/earshot/earshotd.env' || true)
  [ -z "$traces" ] || fail "left after purge: $(echo "$traces" | tr '\n' ' ')"
  [ "$(ls -A "$root/etc/earshot")" = earshotd.env ] ||
    fail "/etc/earshot after purge holds $(ls -A "$root/etc/earshot" | tr '\n' ' ')(expected earshotd.env only)"
  echo "deb-$arch: purged; only the administrator's earshotd.env was left (and the earshot user)"
  unmount_all
}

for stage in $stages; do
  case "$stage" in
    bundle) check_bundle ;;
    deb-amd64 | deb-i386 | deb-arm64) check_deb "${stage#deb-}" ;;
    deploy) tests/packaging/deploy_test.sh ;;
    *) fail "unknown stage '$stage' (expected bundle, deb-amd64, deb-i386, deb-arm64, deploy)" ;;
  esac
done
echo "check-packages: passed ($stages)"
