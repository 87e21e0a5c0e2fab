#!/usr/bin/env bash
# scripts/deploy.sh end to end: an sshd of the test's own (its keys, its configuration,
# the loopback, a free port) stands in for the robot, and this machine (x86-64) is the
# robot. Checked:
#   - the amd64 bundle is deployed into a prefix, the service started (earshotd-service:
#     no systemd runs here) and its status line printed;
#   - a second deploy (an upgrade) keeps the configuration the robot's user edited and
#     restarts the daemon;
#   - --dry-run changes nothing, for the bundle and for the .deb (whose real install
#     scripts/check-packages.sh covers); the Pepper (i686) bundle and the i386 .deb are
#     refused, naming both architectures; an unreachable robot is a clear error.
# Needs root (sshd) and scripts/package.sh amd64 i386 first.
set -euo pipefail
cd "$(dirname "$0")/../.."

. packaging/version.sh  # version, deb_version
for p in "build/packages/earshot-amd64-$version.tar.gz" "build/packages/earshot-pepper-$version.tar.gz" \
         build/packages/earshot_*_amd64.deb build/packages/earshot_*_i386.deb; do
  [ -r "$p" ] || { echo "deploy_test: $p missing (scripts/package.sh)" >&2; exit 1; }
done
fail() { echo "deploy_test: FAILED: $*" >&2; exit 1; }

tmp=$(mktemp -d)
sshd_pid=""
cleanup() {
  [ -x "$tmp/robot/earshot/earshotd-service" ] && "$tmp/robot/earshot/earshotd-service" stop >/dev/null 2>&1
  [ -n "$sshd_pid" ] && kill "$sshd_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

# The robot's sshd: root may log in with the test's key only.
ssh-keygen -q -t ed25519 -N '' -f "$tmp/host_key"
ssh-keygen -q -t ed25519 -N '' -f "$tmp/client_key"
cp "$tmp/client_key.pub" "$tmp/authorized_keys"
port=$((20000 + RANDOM % 20000))
cat >"$tmp/sshd_config" <<EOF
Port $port
ListenAddress 127.0.0.1
HostKey $tmp/host_key
AuthorizedKeysFile $tmp/authorized_keys
PidFile $tmp/sshd.pid
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
EOF
mkdir -p /run/sshd  # sshd's privilege separation folder
"$(command -v sshd || echo /usr/sbin/sshd)" -f "$tmp/sshd_config" -D -e 2>"$tmp/sshd.log" &
sshd_pid=$!
ssh_opts=(-p "$port" -i "$tmp/client_key" -o StrictHostKeyChecking=no
          -o "UserKnownHostsFile=$tmp/known_hosts" -o LogLevel=ERROR)
for _ in $(seq 50); do
  ssh "${ssh_opts[@]}" -o BatchMode=yes root@127.0.0.1 true 2>/dev/null && break
  sleep 0.2
done
ssh "${ssh_opts[@]}" -o BatchMode=yes root@127.0.0.1 true || fail "the test's sshd did not come up: $(cat "$tmp/sshd.log")"

# No microphone array here: ALSA's null device (silence, unpaced), no real-time
# priorities, no DDS. Everything else is the bundle's default configuration.
sed -e 's/^device = "default"/device = "null"/' -e 's/^capture_priority = 70/capture_priority = 0/' \
    -e 's/^worker_priority = 60/worker_priority = 0/' -e 's/^lock_memory = true/lock_memory = false/' \
    -e 's/^dds = true/dds = false/' systemd/earshotd.toml >"$tmp/robot.toml"
grep -q '^device = "null"' "$tmp/robot.toml" && grep -q '^dds = false' "$tmp/robot.toml" ||
  fail "could not derive the test configuration from systemd/earshotd.toml"
prefix="$tmp/robot/earshot"
deploy() { scripts/deploy.sh "${ssh_opts[@]}" "$@" root@127.0.0.1; }
running_pid() { cat "$prefix/run/earshotd.pid"; }

# 1. Dry run: the architecture is checked, nothing is copied or installed.
out=$(deploy --dry-run --prefix "$prefix" --config "$tmp/robot.toml")
echo "$out"
echo "$out" | grep -q "earshot-amd64-$version.tar.gz (amd64) to root@127.0.0.1 (x86_64)" || fail "dry run: $out"
echo "$out" | grep -q "install.sh --prefix" || fail "dry run does not show the install step"
[ ! -e "$prefix" ] || fail "the dry run installed something"

# ... and for a Debian robot: the .deb of its dpkg architecture, installed by apt. (Only
# dry: a real run would install into this machine's own system; scripts/check-packages.sh
# installs the same .deb with apt into a fresh root.)
out=$(deploy --deb --dry-run)
echo "$out"
echo "$out" | grep -q "earshot_${deb_version}_amd64.deb (amd64) to root@127.0.0.1 (x86_64)" || fail "deb dry run: $out"
echo "$out" | grep -q "apt-get install -y -q ./earshot_${deb_version}_amd64.deb" || fail "deb dry run: $out"
if out=$(deploy --deb --dry-run --package "build/packages/earshot_${deb_version}_i386.deb" 2>&1); then
  fail "the i386 .deb was accepted for an amd64 robot: $out"
fi
echo "$out" | grep -q "refusing: .*_i386.deb is for i386, but root@127.0.0.1 is amd64" || fail "deb refusal: $out"

# 2. First deployment.
out=$(deploy --prefix "$prefix" --config "$tmp/robot.toml")
echo "$out"
echo "$out" | tail -1 | grep -q "^earshotd is running (pid [0-9]*): " || fail "no status line: $out"
pid=$(running_pid)
[ "$(cat "/proc/$pid/comm")" = earshotd ] || fail "pid $pid is $(cat "/proc/$pid/comm"), not earshotd"
grep -q "on ALSA 'null'" "$prefix/log/earshotd.log" || fail "the daemon's log: $(cat "$prefix/log/earshotd.log")"
"$prefix/bin/earshotd" --version | grep -q "^earshotd $version " || fail "installed earshotd --version"
cmp -s "$tmp/robot.toml" "$prefix/etc/earshotd.toml" || fail "--config was not installed"

# 3. An upgrade keeps the robot's own configuration and restarts the daemon.
echo '# edited on the robot' >>"$prefix/etc/earshotd.toml"
out=$(deploy --prefix "$prefix")
echo "$out"
echo "$out" | tail -1 | grep -q "^earshotd is running" || fail "no status line after the upgrade: $out"
tail -1 "$prefix/etc/earshotd.toml" | grep -q 'edited on the robot' || fail "the upgrade replaced the configuration"
[ "$(running_pid)" != "$pid" ] || fail "the upgrade did not restart earshotd"
"$prefix/earshotd-service" stop | grep -q "earshotd stopped" || fail "earshotd-service stop"

# 4. The wrong architecture is refused before anything is copied.
if out=$(deploy --prefix "$tmp/robot/pepper" --package "build/packages/earshot-pepper-$version.tar.gz" 2>&1); then
  fail "the i686 bundle was deployed to an x86_64 robot: $out"
fi
echo "$out"
echo "$out" | grep -q "refusing: .*earshot-pepper-$version.tar.gz is for i386, but root@127.0.0.1 is x86_64" ||
  fail "refusal message: $out"
[ ! -e "$tmp/robot/pepper" ] || fail "something was installed despite the refusal"

# 5. An unreachable robot.
if out=$(scripts/deploy.sh -p 1 -i "$tmp/client_key" root@127.0.0.1 2>&1); then fail "deployed to port 1"; fi
echo "$out" | grep -q "cannot reach root@127.0.0.1 over ssh" || fail "unreachable robot: $out"
echo "deploy_test: passed"
