#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds the station and runs it on the simulated rig:
# synthesises a demo scan of a shipped body on the default 12-head rig, then starts
# scanstationd (config/scanstation.toml: data in build/station-data) on the simulated rig
# replaying that recording at the rig's real pace, and prints the UI's local address.
# Stop it with Ctrl-C. Extra arguments go to scanstationd (e.g. --listen 127.0.0.1:0).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The touch UI's three.js (served from ui/node_modules), exactly as locked.
(cd ui && npm ci --no-audit --no-fund --omit=dev)
scripts/build.sh
demo=build/demo
if [ ! -f "$demo/synthesised/manifest.json" ]; then
  rm -rf "$demo" && mkdir -p "$demo"
  build/bin/scanstation synth --body tests/data/bodies/mh_male_average/body.obj \
    --rig config/rigs/tc2-12.toml --out "$demo/synthesised"
fi
# The operator's token, made once: random, in a file only this user reads (config: access.operator_token_file).
secrets=build/station-secrets
if [ ! -s "$secrets/operator-token" ]; then
  (umask 077 && mkdir -p "$secrets" && head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n' > "$secrets/operator-token")
fi
# The station key, made once: it wraps every scan's key (config: store.station_key_file). Lose it and
# every scan is lost; the scans' work in plain goes to /dev/shm (RAM), never to the disk.
if [ ! -s "$secrets/station-key" ]; then
  (umask 077 && mkdir -p "$secrets" && head -c 32 /dev/urandom | base64 > "$secrets/station-key")
fi
echo "the UI: open the address below in a browser (the API is under /api/v1/, see docs/api/openapi.json)"
echo "the staff screen: the same address + /staff, with the operator's token from $secrets/operator-token"
exec build/bin/scanstationd --config config/scanstation.toml --rig "sim:$demo/synthesised?pace=real" "$@"
