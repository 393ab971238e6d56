#!/usr/bin/env bash
# A user's own fixtures keep the gate green (issue 43): on this checkout (a throwaway clean
# clone, as CI's), import the shared recording under names that sort first, in the middle
# and last, accept the snapshots they get, and run the whole gate again; then put the
# checkout back as it was. Needs ../shared/trials (CI has it); says SKIPPED without it.
set -euo pipefail
cd "$(dirname "$0")/../.."
trial=../shared/trials/comma2k19-example1
if [ ! -d "$trial" ]; then
  echo "user-fixtures: SKIPPED: no $trial beside this checkout"
  exit 0
fi
names=(aaa-first-recording mmm-middle-recording zzz-last-recording)
restore() {
  for n in "${names[@]}"; do rm -rf "fixtures/recorded/$n"; done
  rm -f tests/it/snapshots/*recording*.snap tests/it/snapshots/*recording*.snap.new
}
trap restore EXIT
# The binary the gate's tests use (built by `cargo test`; built here if not).
cargo build --quiet --bin sans
sans=target/debug/sans
for n in "${names[@]}"; do
  "$sans" fixture add --name "$n" \
    --mapping fixtures/recorded/comma2k19-example1.mapping.toml \
    "$trial"/{imu,can_speed,magnetometer,gnss_ublox,global_pose}.csv
done
"$sans" check --fixtures fixtures --no-plots --report target/user-fixtures-report > /dev/null
# Their snapshots accepted as a user would (README step 4: pending, drawn, accepted with
# `sans review`), then the whole gate. The first run fails on the new snapshots, as it must.
( unset CI; cargo test --test it snapshots:: --quiet ) > /dev/null 2>&1 || true
"$sans" review --out target/user-fixtures-review > /dev/null
"$sans" review --accept > /dev/null
new=$(ls tests/it/snapshots | grep -c recording || true)
echo "user-fixtures: ${#names[@]} recordings imported, $new snapshots accepted; the whole gate:"
cargo test
