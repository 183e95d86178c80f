#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds the station and runs it on the simulated rig:
# synthesises a demo scan of a shipped body on the default 12-head rig, replays it through
# the simulated rig at the rig's real pace into a new recording, inspects that, and turns it
# into the fused body cloud (cloud.ply) with its report.
# (Once the daemon lands, this starts scanstationd on the simulated rig and prints the UI's address.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
demo=build/demo
rm -rf "$demo" && mkdir -p "$demo"
build/bin/scanstation synth --body tests/data/bodies/mh_male_average/body.obj \
  --rig config/rigs/tc2-12.toml --out "$demo/synthesised" --dark-band
build/bin/scanstation -v capture --rig "sim:$demo/synthesised?pace=real" --out "$demo/captured"
build/bin/scanstation inspect "$demo/captured"
build/bin/scanstation process "$demo/captured" --out "$demo/processed"
echo "demo in $demo/: frames as PNG ($demo/captured/front-mid/00-white.png), the body cloud as PLY ($demo/processed/cloud.ply)"
