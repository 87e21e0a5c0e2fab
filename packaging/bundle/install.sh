#!/bin/sh
# Installs this earshot bundle on the machine it runs on (scripts/deploy.sh runs it on
# the robot), then (re)starts the service and prints its status line.
#
#   ./install.sh [--prefix DIR] [--config FILE] [--user NAME] [--no-start]
#
#   --prefix DIR   where to install (default: /opt/earshot as root, else ~/earshot)
#   --config FILE  install FILE as etc/earshotd.toml (otherwise an existing one is kept,
#                  and a first installation gets the bundle's defaults)
#   --user NAME    who runs the systemd service (default: nao if it exists, else root)
#   --no-start     install only
#
# With systemd running and root, the service is /etc/systemd/system/earshotd.service;
# otherwise (no systemd, as may be NAOqi OS 2.5, or no root) it is PREFIX/earshotd-service.
set -eu
fail() { echo "install.sh: $*" >&2; exit 1; }

here=$(cd "$(dirname "$0")" && pwd -P)
prefix=""
config=""
user=""
start=yes
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) [ $# -ge 2 ] || fail "--prefix needs a folder"; prefix=$2; shift 2 ;;
    --config) [ $# -ge 2 ] || fail "--config needs a file"; config=$2; shift 2 ;;
    --user) [ $# -ge 2 ] || fail "--user needs a name"; user=$2; shift 2 ;;
    --no-start) start=no; shift ;;
    *) fail "unknown argument '$1' (expected --prefix, --config, --user, --no-start)" ;;
  esac
done

# The bundle's binaries run on one architecture only.
arch=$(cat "$here/ARCH")
machine=$(uname -m)
case "$arch:$machine" in
  i386:i386 | i386:i486 | i386:i586 | i386:i686 | amd64:x86_64 | arm64:aarch64) ;;
  *) fail "this bundle is for $arch, but this machine is $machine" ;;
esac

if [ -z "$prefix" ]; then
  if [ "$(id -u)" -eq 0 ]; then prefix=/opt/earshot; else prefix=$HOME/earshot; fi
fi
if [ -n "$config" ] && [ ! -r "$config" ]; then fail "--config '$config': no such file"; fi
mkdir -p "$prefix" || fail "cannot create '$prefix'"
prefix=$(cd "$prefix" && pwd -P)

systemd=no
if [ -d /run/systemd/system ] && [ "$(id -u)" -eq 0 ]; then systemd=yes; fi

# A running service is stopped before its files are replaced.
if [ $systemd = yes ]; then
  systemctl stop earshotd.service 2>/dev/null || true
elif [ -x "$prefix/earshotd-service" ]; then
  "$prefix/earshotd-service" stop >/dev/null
fi

# Everything but the configuration is the bundle's: replaced as a whole.
for item in bin lib libexec licences share systemd earshotd-service install.sh README.md LICENSE \
            NOTICE ARCH VERSION; do
  rm -rf "$prefix/$item.new"
  cp -R "$here/$item" "$prefix/$item.new"
  rm -rf "$prefix/$item"
  mv "$prefix/$item.new" "$prefix/$item"
done
mkdir -p "$prefix/etc"
if [ -n "$config" ]; then
  cp "$config" "$prefix/etc/earshotd.toml"
elif [ ! -e "$prefix/etc/earshotd.toml" ]; then
  cp "$here/etc/earshotd.toml" "$prefix/etc/earshotd.toml"
fi
# The bundle's defaults stay beside the configuration in use, for comparison.
cp "$here/etc/earshotd.toml" "$prefix/etc/earshotd.toml.bundle"
echo "earshot $(cat "$prefix/VERSION") installed in $prefix"

[ $start = yes ] || exit 0
if [ $systemd = yes ]; then
  if [ -z "$user" ]; then
    if id nao >/dev/null 2>&1; then user=nao; else user=root; fi
  fi
  unit=/etc/systemd/system/earshotd.service
  sed -e "s|@PREFIX@|$prefix|g" -e "s|@USER@|$user|g" "$prefix/systemd/earshotd.service.in" \
    >"$unit.new"
  mv "$unit.new" "$unit"
  systemctl daemon-reload
  systemctl enable earshotd.service >/dev/null 2>&1
  systemctl reset-failed earshotd.service 2>/dev/null || true
  systemctl restart earshotd.service || true
  sleep 2
  state=$(systemctl is-active earshotd.service || true)
  echo "earshotd is $state: $(systemctl show -p StatusText --value earshotd.service)"
  [ "$state" = active ]
else
  "$prefix/earshotd-service" start >/dev/null
  "$prefix/earshotd-service" status
fi
