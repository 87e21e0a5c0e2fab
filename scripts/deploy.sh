#!/usr/bin/env bash
# Deploys earshot to a robot over ssh in one command: copies the package that matches
# the robot's architecture, installs it, restarts the service and prints its status line.
#
#   scripts/deploy.sh [options] USER@HOST
#
#   --bundle         the self-contained bundle (default): build/packages/earshot-pepper-*
#                    for an i686 robot (Pepper), earshot-amd64-* or earshot-arm64-*
#   --deb            the .deb instead, for a robot running Debian (installed with apt,
#                    which fetches its dependencies; sudo when USER is not root)
#   --package FILE   this bundle or .deb rather than the one build/packages/ has
#   --prefix DIR     where the bundle goes on the robot (default: /opt/earshot as root,
#                    else ~/earshot)
#   --config FILE    install FILE as the daemon's configuration (a bundle keeps the
#                    robot's own otherwise; a .deb keeps /etc/earshot/earshotd.toml)
#   --dry-run        check the robot's architecture, then print what would be run
#   -p PORT, -i IDENTITY, -o OPTION   passed to ssh
#
# The packages come from scripts/package.sh. Exit status: 0 when the service is running.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
fail() { echo "deploy: $*" >&2; exit 1; }

kind=bundle
package=""
prefix=""
config=""
dry_run=no
ssh_options=(-o BatchMode=yes -o ConnectTimeout=10)
target=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle) kind=bundle; shift ;;
    --deb) kind=deb; shift ;;
    --package) [ $# -ge 2 ] || usage; package=$2; shift 2 ;;
    --prefix) [ $# -ge 2 ] || usage; prefix=$2; shift 2 ;;
    --config) [ $# -ge 2 ] || usage; config=$2; shift 2 ;;
    --dry-run) dry_run=yes; shift ;;
    -p) [ $# -ge 2 ] || usage; ssh_options+=(-p "$2"); shift 2 ;;
    -i) [ $# -ge 2 ] || usage; ssh_options+=(-i "$2"); shift 2 ;;
    -o) [ $# -ge 2 ] || usage; ssh_options+=(-o "$2"); shift 2 ;;
    -h | --help) usage ;;
    -*) echo "deploy: unknown option '$1'" >&2; usage ;;
    *) [ -z "$target" ] || fail "one USER@HOST only ('$target', then '$1')"; target=$1; shift ;;
  esac
done
[ -n "$target" ] || usage
[ -z "$config" ] || [ -r "$config" ] || fail "--config '$config': no such file"
[ -z "$package" ] || [ -r "$package" ] || fail "--package '$package': no such file"

remote() {  # command (one string, run by the robot's shell)
  ssh "${ssh_options[@]}" "$target" "$1"
}
quote() { printf '%q' "$1"; }

# What the robot is: its kernel's machine name and, on Debian, dpkg's architecture.
facts=$(remote 'uname -m; command -v dpkg >/dev/null && dpkg --print-architecture || echo none') ||
  fail "cannot reach $target over ssh"
machine=$(echo "$facts" | sed -n 1p)
dpkg_arch=$(echo "$facts" | sed -n 2p)
case "$machine" in
  i386 | i486 | i586 | i686) robot_arch=i386 ;;
  x86_64) robot_arch=amd64 ;;
  aarch64 | arm64) robot_arch=arm64 ;;
  *) fail "$target is a '$machine' machine: earshot is packaged for i686 (Pepper), x86_64 and aarch64" ;;
esac

. packaging/version.sh  # version, deb_version
if [ "$kind" = deb ]; then
  [ "$dpkg_arch" != none ] || fail "$target has no dpkg: deploy the bundle (--bundle) instead"
  package=${package:-build/packages/earshot_${deb_version}_$dpkg_arch.deb}
  [ -r "$package" ] || fail "$package: not built (scripts/package.sh)"
  package_arch=$(dpkg-deb -f "$package" Architecture) || fail "$package: not a Debian package"
  [ "$package_arch" = "$dpkg_arch" ] ||
    fail "refusing: $package is for $package_arch, but $target is $dpkg_arch ($machine)"
else
  if [ -z "$package" ]; then
    case "$robot_arch" in
      i386) package=build/packages/earshot-pepper-$version.tar.gz ;;
      *) package=build/packages/earshot-$robot_arch-$version.tar.gz ;;
    esac
    [ -r "$package" ] || fail "$package: not built (scripts/package.sh)"
  fi
  package_arch=$(tar -xzOf "$package" --wildcards '*/ARCH' 2>/dev/null) ||
    fail "$package: not an earshot bundle (no ARCH file)"
  [ "$package_arch" = "$robot_arch" ] ||
    fail "refusing: $package is for $package_arch, but $target is $machine"
fi
echo "deploy: $package ($package_arch) to $target ($machine)"

# The steps, as the robot's shell runs them, in a temporary folder of its own.
name=$(basename "$package")
pick_sudo='if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi; '
if [ "$kind" = deb ]; then
  install="$pick_sudo"'$sudo apt-get install -y -q ./'"$(quote "$name")"' >/dev/null'
  if [ -n "$config" ]; then
    install+=' && $sudo cp config.toml /etc/earshot/earshotd.toml'
  fi
  install+=' && $sudo systemctl restart earshotd.service; sleep 2;'
  install+=' state=$(systemctl is-active earshotd.service);'
  install+=' echo "earshotd is $state: $(systemctl show -p StatusText --value earshotd.service)";'
  install+=' [ "$state" = active ]'
else
  install='tar -xzf '"$(quote "$name")"' && ./'"$(quote "${name%.tar.gz}")"'/install.sh'
  [ -z "$prefix" ] || install+=" --prefix $(quote "$prefix")"
  [ -z "$config" ] || install+=' --config config.toml'
fi

if [ "$dry_run" = yes ]; then
  echo "deploy: dry run; would copy $package${config:+ and $config} to a temporary folder on $target, then run there:"
  echo "  $install"
  exit 0
fi

scratch=$(remote 'mktemp -d /tmp/earshot-deploy.XXXXXX') || fail "cannot make a folder on $target"
cleanup() { remote "rm -rf $(quote "$scratch")" || true; }
trap cleanup EXIT
remote "cat >$(quote "$scratch/$name")" <"$package" || fail "copying $package to $target failed"
if [ -n "$config" ]; then
  remote "cat >$(quote "$scratch/config.toml")" <"$config" || fail "copying $config failed"
fi
# The installer's last line is the service's status line.
remote "cd $(quote "$scratch") && $install" || fail "the service on $target is not running (see above)"
