#!/usr/bin/env bash
# Regenerate every folder of results/ from scratch with the commands of
# results/README.md, printing each one's wall time. About a quarter of an
# hour on 2 cores (the calibration is most of it).
#   bash results/regenerate.sh            # all folders
#   bash results/regenerate.sh paper map-inertial-control   # some
set -euo pipefail
set -f  # keys such as mechanism.friction_coulomb[0] are words, not patterns
cd "$(dirname "$0")/.."
[ -n "${VAMP:-}" ] || cargo build --release --locked
vamp=${VAMP:-target/release/vamp}
declare -A cmd=(
  [paper]="paper"
  [optimise-inertial]="optimise studies/optimise-inertial.toml --quiet"
  [optimise-inertial-unrated]="optimise studies/optimise-inertial-unrated.toml --quiet"
  [optimise-inertia-free]="optimise studies/optimise-inertia-free.toml --quiet"
  [optimise-inertia-free-unrated]="optimise studies/optimise-inertia-free-unrated.toml --quiet"
  [optimise-controller]="optimise studies/optimise-controller.toml --quiet"
  [front-inertial]="optimise studies/front-inertial.toml --quiet"
  [front-inertia-free]="optimise studies/front-inertia-free.toml --quiet"
  [map-inertial-control]="map studies/map-inertial-control.toml --x generator.resistance --y mechanism.l2 --quiet"
  [map-inertial-resistor]="map studies/map-inertial-resistor.toml --x generator.resistance --y mechanism.l2 --quiet"
  [gear-vs-dyad]="optimise studies/gear-vs-dyad.toml --quiet"
  [gear-vs-dyad-unrated]="optimise studies/gear-vs-dyad-unrated.toml --quiet"
  [front-gear-vs-dyad]="optimise studies/front-gear-vs-dyad.toml --quiet"
  [geometries]="compare studies/geometries.toml --quiet"
  [circuits]="compare studies/circuits.toml --quiet"
  [frf-inertia-free-resistor]="frf studies/frf-inertia-free-resistor.toml --quiet"
  [frf-inertia-free-control]="frf studies/frf-inertia-free-control.toml --quiet"
  [frf-inertia-free-open]="frf studies/frf-inertia-free-open.toml --quiet"
  [frf-inertial-open]="frf studies/frf-inertial-open.toml --quiet"
  [frf-inertial-resistor]="frf studies/frf-inertial-resistor.toml --quiet"
  [frf-inertial-control]="frf studies/frf-inertial-control.toml --quiet"
  [frf-optimum-inertia-free]="frf studies/frf-optimum-inertia-free.toml --quiet"
  [frf-optimum-inertial]="frf studies/frf-optimum-inertial.toml --quiet"
  [rlc-inertia-free]="optimise studies/rlc-inertia-free.toml --quiet"
  [rlc-inertial]="optimise studies/rlc-inertial.toml --quiet"
  [map-rlc-inertia-free]="map studies/rlc-inertia-free.toml --x generator.capacitance --y generator.resistance --at results/rlc-inertia-free/best.json --quiet"
  [map-friction-inertia-free-resistor]="map studies/map-friction-inertia-free-resistor.toml --x mechanism.friction_coulomb[0] --y generator.resistance --points 15 --quiet"
  [map-friction-inertia-free-control]="map studies/map-friction-inertia-free-control.toml --x mechanism.friction_coulomb[0] --y generator.resistance --points 15 --quiet"
  [sensitivity-inertial]="sensitivity studies/sensitivity-inertial.toml --quiet"
  [paper-thresholds]="thresholds studies/paper-thresholds.toml --quiet"
  [paper-calibration]="calibrate studies/paper-calibration.toml --quiet"
)
order=(paper optimise-inertial optimise-inertial-unrated optimise-inertia-free
  optimise-inertia-free-unrated optimise-controller front-inertial front-inertia-free
  map-inertial-control map-inertial-resistor gear-vs-dyad gear-vs-dyad-unrated
  front-gear-vs-dyad geometries circuits frf-inertia-free-resistor frf-inertia-free-control
  frf-inertia-free-open frf-inertial-open frf-inertial-resistor frf-inertial-control
  frf-optimum-inertia-free frf-optimum-inertial rlc-inertia-free rlc-inertial
  map-rlc-inertia-free map-friction-inertia-free-resistor map-friction-inertia-free-control
  sensitivity-inertial paper-thresholds paper-calibration)
if [ $# -gt 0 ]; then order=("$@"); fi
for f in "${order[@]}"; do
  [ -n "${cmd[$f]:-}" ] || { echo "unknown results folder: $f" >&2; exit 2; }
  rm -rf "results/$f"
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  $vamp ${cmd[$f]} --out "results/$f" > /dev/null
  end=$(date +%s.%N)
  if [ "$f" = sensitivity-inertial ]; then
    # the other three methods into the same folder (they share the journal)
    for m in oat local morris; do
      # shellcheck disable=SC2086
      $vamp ${cmd[$f]} --method $m --resume --out "results/$f" > /dev/null
    done
    end=$(date +%s.%N)
  fi
  rm -f "results/$f/.vamp.lock"
  printf '%-32s %8.1f s   vamp %s --out results/%s\n' "$f" "$(echo "$end - $start" | bc)" "${cmd[$f]}" "$f"
done
