#!/bin/sh
# The daemon's systemd unit cannot lose its hardening: systemd-analyze rates the unit's exposure
# (0.0 to 10.0, lower is better) and this fails above 2.0. Then the unit is verified as systemd
# would load it (unknown or misspelt keys, bad values, a missing binary), in a scratch root: the
# machine running the tests need not run systemd, nor have the daemon installed.
# Usage: check_unit.sh UNIT_FILE. Exit 77 (skipped) where systemd-analyze is missing.
set -eu
unit=${1:?usage: check_unit.sh UNIT_FILE}
# --threshold counts in tenths of the exposure that systemd-analyze prints: 20 is 2.0.
threshold=20

if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "check_unit: systemd-analyze is not installed (Debian package systemd); skipped"
  exit 77
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

if ! systemd-analyze security --offline=yes --threshold="$threshold" "$unit" >"$scratch/security" 2>&1; then
  cat "$scratch/security"
  echo "check_unit: $unit: exposure above 2.0 (the table above lists each setting's share)"
  exit 1
fi
grep "Overall exposure level" "$scratch/security"

# The scratch root: the unit where an installer puts it, the system's own units (the targets it
# names), and an empty executable at the ExecStart path, which verify requires to exist.
root=$scratch/root
name=$(basename "$unit")
mkdir -p "$root/etc/systemd/system" "$root/usr/lib/systemd"
cp "$unit" "$root/etc/systemd/system/$name"
cp -a /usr/lib/systemd/system "$root/usr/lib/systemd/"
binary=$(sed -n 's/^ExecStart=[-@:+!]*\([^ ]*\).*/\1/p' "$unit")
mkdir -p "$root$(dirname "$binary")"
printf '#!/bin/sh\n' >"$root$binary"
chmod 755 "$root$binary"
# verify exits 0 on unknown keys and only warns: any output at all is a failure.
if ! systemd-analyze verify --root="$root" --man=no "$name" >"$scratch/verify" 2>&1 || [ -s "$scratch/verify" ]; then
  sed "s|$root||g" "$scratch/verify"
  echo "check_unit: $unit: systemd-analyze verify reported the above"
  exit 1
fi
echo "check_unit: $unit: verified"
