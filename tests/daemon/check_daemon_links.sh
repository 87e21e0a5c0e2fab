#!/usr/bin/env bash
# earshotd links none of the simulator: no libsamplerate among its NEEDED entries and no
# earshot::sim symbol inside it (docs/DESIGN.md, module map). readelf and nm read any
# target's ELF, so the check runs for the cross builds too.
#   check_daemon_links.sh EARSHOTD [EARSHOT]   (EARSHOT: the CLI, which must link it)
set -euo pipefail
daemon=$1
cli=${2:-}
status=0
needed=$(readelf -d "$daemon" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
if [ -z "$needed" ]; then
  echo "check_daemon_links: no NEEDED entry in '$daemon' (not a dynamic ELF?)" >&2
  exit 1
fi
for forbidden in libsamplerate; do
  if grep -q "^$forbidden" <<<"$needed"; then
    echo "check_daemon_links: '$daemon' needs $forbidden (the simulator's)" >&2
    status=1
  fi
done
nm=${NM:-nm}
sim_symbols=$("$nm" -C "$daemon" | grep -c 'earshot::sim::' || true)
if [ "$sim_symbols" -ne 0 ]; then
  echo "check_daemon_links: '$daemon' holds $sim_symbols earshot::sim symbols" >&2
  status=1
fi
# The check itself must be able to fail: the CLI links the simulator, so it must show both.
if [ -n "$cli" ]; then
  if ! readelf -d "$cli" | grep -q 'NEEDED.*libsamplerate' ||
     [ "$("$nm" -C "$cli" | grep -c 'earshot::sim::' || true)" -eq 0 ]; then
    echo "check_daemon_links: '$cli' shows no simulator: the check cannot see one" >&2
    status=1
  fi
fi
[ $status -eq 0 ] && echo "check_daemon_links: '$daemon' needs: $(tr '\n' ' ' <<<"$needed")"
exit $status
