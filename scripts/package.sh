#!/usr/bin/env bash
# Builds earshot's release packages into build/packages/:
#   earshot_<version>_amd64.deb, _arm64.deb, _i386.deb (i386: the Pepper toolchain, no AVX)
#   earshot-pepper-<version>.tar.gz  the self-contained i686 bundle (its own libc and
#                                    dynamic loader: runs on any i686 Linux, whatever its glibc)
#   earshot-amd64-<version>.tar.gz, earshot-arm64-<version>.tar.gz  the same for those machines
# Each architecture is built with its CMake preset (package-amd64, -i386, -arm64: Release,
# installed under /usr), installed into a staging folder, checked with lintian (no error
# may remain) and summarized in build/packages/packages.txt (size, Depends).
#
#   scripts/package.sh [amd64] [i386] [arm64]     (default: all three)
set -euo pipefail
cd "$(dirname "$0")/.."

archs=${*:-amd64 i386 arm64}
out=build/packages
jobs=$(nproc)
mkdir -p "$out"

fail() { echo "package: $*" >&2; exit 1; }
size_kib() { echo $(( ($(stat -c %s "$1") + 1023) / 1024 )); }  # file size, KiB rounded up

. packaging/version.sh  # version, deb_version (checked to agree)

# Per architecture: the cross tools' prefix, Debian's multiarch folder, the dynamic loader.
arch_field() {  # arch triple|multiarch|loader
  local triple multiarch loader
  case "$1" in
    amd64) triple=x86_64-linux-gnu multiarch=x86_64-linux-gnu loader=ld-linux-x86-64.so.2 ;;
    i386) triple=i686-linux-gnu multiarch=i386-linux-gnu loader=ld-linux.so.2 ;;
    arm64) triple=aarch64-linux-gnu multiarch=aarch64-linux-gnu loader=ld-linux-aarch64.so.1 ;;
    *) fail "unknown architecture '$1' (expected amd64, i386 or arm64)" ;;
  esac
  echo "${!2}"
}
# The git revision the build's binaries report in --version, as the build wrote it
# (cmake/WriteRevision.cmake), for the bundle's VERSION file.
built_revision() {  # arch
  local header="build/package-$1/generated/earshot/revision.hpp"
  local revision
  revision=$(sed -n 's/.*kRevision = "\(.*\)";/\1/p' "$header" 2>/dev/null)
  [ -n "$revision" ] || fail "$header: no revision (was the build run?)"
  echo "$revision"
}
bundle_name_of() {
  case "$1" in
    i386) echo "earshot-pepper-$version" ;;
    *) echo "earshot-$1-$version" ;;
  esac
}

# Builds and installs one architecture into $out/stage-<arch> (the /usr tree).
stage_tree() {  # arch
  local arch=$1 stage="$out/stage-$1" build="build/package-$1"
  echo "=== $arch: build ($build)"
  cmake --preset "package-$arch" >/dev/null
  cmake --build --preset "package-$arch" -j "$jobs"
  rm -rf "$stage"
  DESTDIR="$PWD/$stage" cmake --install "$build" --component runtime >/dev/null
  # Release binaries without their symbol tables (lintian: unstripped-binary-or-object).
  local strip=strip
  [ "$arch" = amd64 ] || strip="$(arch_field "$arch" triple)-strip"
  "$strip" --strip-unneeded --remove-section=.comment --remove-section=.note \
    "$stage/usr/bin/earshot" "$stage/usr/sbin/earshotd"
}

# The Depends: of the binaries' shared libraries, from the libraries' own symbols files
# (dpkg-shlibdeps, for the target architecture), plus systemd for the unit and its user.
shlib_depends() {  # arch stage
  local arch=$1 stage=$2 scratch
  scratch=$(mktemp -d)
  mkdir -p "$scratch/debian"
  printf 'Source: earshot\n\nPackage: earshot\nArchitecture: any\n' >"$scratch/debian/control"
  local depends
  depends=$(cd "$scratch" && DEB_HOST_ARCH=$arch dpkg-shlibdeps -O \
              "$OLDPWD/$stage/usr/bin/earshot" "$OLDPWD/$stage/usr/sbin/earshotd" |
            sed -n 's/^shlibs:Depends=//p')
  rm -rf "$scratch"
  [ -n "$depends" ] || fail "$arch: dpkg-shlibdeps found no dependencies"
  echo "$depends, systemd"
}

build_deb() {  # arch
  local arch=$1 stage="$out/stage-$1"
  local deb="$out/earshot_${deb_version}_$arch.deb"
  echo "=== $arch: $deb"
  local doc="$stage/usr/share/doc/earshot"
  install -m 644 packaging/debian/copyright "$doc/copyright"
  gzip -9n <packaging/debian/changelog >"$doc/changelog.Debian.gz"
  find "$stage/usr/share/man" -type f -name '*.[1-8]' -exec gzip -9nf {} +
  chmod 644 "$doc/changelog.Debian.gz"
  # The administrator edits /etc/earshot/earshotd.toml: dpkg keeps their changes.
  mkdir -p "$stage/DEBIAN"
  echo /etc/earshot/earshotd.toml >"$stage/DEBIAN/conffiles"
  install -m 755 packaging/debian/postinst packaging/debian/prerm packaging/debian/postrm \
    "$stage/DEBIAN/"
  local depends size
  depends=$(shlib_depends "$arch" "$stage")
  size=$(du -sk --exclude=DEBIAN "$stage" | cut -f1)
  sed -e "s/@VERSION@/$deb_version/" -e "s/@ARCH@/$arch/" -e "s/@INSTALLED_SIZE@/$size/" \
      -e "s/@DEPENDS@/$depends/" packaging/debian/control.in >"$stage/DEBIAN/control"
  (cd "$stage" && find . -path ./DEBIAN -prune -o -type f -printf '%P\n' | sort |
     xargs md5sum >DEBIAN/md5sums)
  chmod 644 "$stage/DEBIAN/control" "$stage/DEBIAN/conffiles" "$stage/DEBIAN/md5sums"
  find "$stage" -type d -exec chmod 755 {} +
  dpkg-deb --root-owner-group -Zxz --build "$stage" "$deb" >/dev/null
  # No error may remain; warnings are shown and recorded.
  lintian --fail-on error --tag-display-limit 0 "$deb" | tee "$out/lintian-$arch.txt" ||
    fail "$deb: lintian reports errors (see $out/lintian-$arch.txt)"
  printf '%s: %s KiB (installed %s KiB)\n  Depends: %s\n' "$(basename "$deb")" \
    "$(size_kib "$deb")" "$size" "$depends" >>"$out/packages.txt"
}

# Every shared library an ELF file needs, by path in the target's multiarch folders,
# recursively (readelf, so that it works for any architecture without running anything).
library_closure() {  # arch file...
  local arch=$1
  shift
  local multiarch readelf
  multiarch=$(arch_field "$arch" multiarch)
  readelf="$(arch_field "$arch" triple)-readelf"
  command -v "$readelf" >/dev/null || readelf=readelf
  local -A seen=()
  local queue=("$@") found=()
  while [ ${#queue[@]} -gt 0 ]; do
    local file=${queue[0]}
    queue=("${queue[@]:1}")
    local needed
    for needed in $("$readelf" -d "$file" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      [ -z "${seen[$needed]:-}" ] || continue
      seen[$needed]=1
      local path=""
      for dir in /lib/$multiarch /usr/lib/$multiarch; do
        if [ -e "$dir/$needed" ]; then path=$(readlink -f "$dir/$needed"); break; fi
      done
      [ -n "$path" ] || fail "$arch: $file needs $needed, not found under /lib/$multiarch"
      found+=("$needed=$path")
      queue+=("$path")
    done
  done
  printf '%s\n' "${found[@]}"
}

# Each bundled library travels with its Debian package's copyright file.
bundle_licence() {  # root library_path
  local package
  # dpkg knows a file by the path its package ships (/lib/..., where /lib is /usr/lib).
  package=$( (dpkg -S "$2" 2>/dev/null || dpkg -S "${2#/usr}" 2>/dev/null) | head -1 |
            cut -d: -f1) ||
    fail "$2: no Debian package owns it (its licence cannot be bundled)"
  [ -n "$package" ] && [ -r "/usr/share/doc/$package/copyright" ] ||
    fail "$2: no copyright file for its package '${package:-?}'"
  cp "/usr/share/doc/$package/copyright" "$1/licences/$package.copyright"
}

# A self-contained tree: the binaries run through the bundled dynamic loader with the
# bundled libraries, so nothing of the target's own libc is used.
build_bundle() {  # arch
  local arch=$1 stage="$out/stage-$1" name
  name=$(bundle_name_of "$arch")
  local root="$out/bundle-$arch/$name"
  echo "=== $arch: $out/$name.tar.gz"
  rm -rf "$out/bundle-$arch"
  mkdir -p "$root"/{bin,libexec,lib,licences,etc,share/earshot,systemd}
  cp "$stage/usr/sbin/earshotd" "$stage/usr/bin/earshot" "$root/libexec/"
  local entry loader
  loader=$(arch_field "$arch" loader)
  while IFS= read -r entry; do
    cp "${entry#*=}" "$root/lib/${entry%%=*}"
    bundle_licence "$root" "${entry#*=}"
  done < <(library_closure "$arch" "$root/libexec/earshotd" "$root/libexec/earshot"
           echo "$loader=$(readlink -f "/lib/$(arch_field "$arch" multiarch)/$loader")")
  chmod 755 "$root/lib/$loader"
  for program in earshotd earshot; do
    sed -e "s/@PROGRAM@/$program/g" -e "s/@LOADER@/$loader/g" packaging/bundle/launcher.in \
      >"$root/bin/$program"
    chmod 755 "$root/bin/$program"
  done
  cp -r "$stage/usr/share/earshot/models" "$stage/usr/share/earshot/samples" "$root/share/earshot/"
  cp "$stage/etc/earshot/earshotd.toml" "$root/etc/"
  install -m 755 packaging/bundle/earshotd-service packaging/bundle/install.sh "$root/"
  cp packaging/bundle/earshotd.service.in "$root/systemd/"
  cp packaging/bundle/README.md LICENSE NOTICE "$root/"
  echo "$arch" >"$root/ARCH"
  echo "$version (git $(built_revision "$arch"))" >"$root/VERSION"
  tar -C "$out/bundle-$arch" --owner=0 --group=0 --numeric-owner -czf "$out/$name.tar.gz" "$name"
  printf '%s.tar.gz: %s KiB (%s libraries bundled, loader %s)\n' "$name" \
    "$(size_kib "$out/$name.tar.gz")" "$(ls "$root/lib" | wc -l)" \
    "$loader" >>"$out/packages.txt"
}

: >"$out/packages.txt"
for arch in $archs; do
  arch_field "$arch" triple >/dev/null
  stage_tree "$arch"
  build_deb "$arch"
  build_bundle "$arch"
done
echo
cat "$out/packages.txt"
