#!/usr/bin/env bash
# Re-make every README image that shows the current code (the "before" images are kept:
# they show older commits, as their captions say). Run from the repository root:
#   bash docs/make_images.sh
set -euo pipefail
M=${MARINEOPT:-.venv/bin/marineopt}
for p in ocean tropical coastal storm crater-lake overcast; do
  $M render --preset "$p" --out "docs/images/$p.png" --overwrite
done
$M render --preset storm --width 480 --height 270 --out docs/images/storm_after.png --overwrite
$M render --preset overcast --width 480 --height 270 --out docs/images/overcast_after.png --overwrite
$M render --preset storm --out docs/images/storm_foam.png --overwrite
$M render docs/scenes/nearfield.toml --out docs/images/nearfield_after.png --overwrite
$M render --preset tropical --out docs/images/bottom_tropical_after.png --overwrite
for s in "" _seagrass _coral; do
  $M render "docs/scenes/tropical_close$s.toml" --out "docs/images/bottom_tropical_close${s:-_after}.png" --overwrite
done
$M sky --sun-elevation 30 --sun-azimuth 200 --cloud-coverage 0.4 --width 384 --out docs/images/sky_clouds_c04.png --overwrite
$M figures --out docs/images/figures --overwrite
