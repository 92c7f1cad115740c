#!/usr/bin/env bash
# Writes the paper's state points (phi x e_n) as scene files beside this script:
# phi in {0.49, 0.52, 0.55, 0.57, 0.586} x e_n in {0.5, 0.7, 0.9} -> phi<phi>_en<en>.toml.
# Fields and units: docs/scenes.md. Rerun after editing; commit the files it writes.
# usage: datasets/scenes/make_scenes.sh
set -euo pipefail
cd "$(dirname "$0")"
for phi in 0.49 0.52 0.55 0.57 0.586; do
  for en in 0.5 0.7 0.9; do
    name="phi${phi}_en${en}"
    cat >"$name.toml" <<TOML
# The paper's sheared box at phi = $phi, e_n = $en (Artoni et al., docs/physics.md k).
# Written by datasets/scenes/make_scenes.sh; fields and units: docs/scenes.md.
# Units: length d (diameters are uniform in [0.9, 1.1], mean 1), mass m of a grain of
# diameter 1 (density 6/pi), time tau = sqrt(m/kn).
name = "$name"

[box]
L = 20.0                        # N = phi L^3 / (pi <d^3> / 6), <d^3> = 1.01

[particles]
phi = $phi
diameter = { min = 0.9, max = 1.1 }
density = 1.909859317102744     # 6/pi: a grain of diameter 1 has mass 1

[contact]                       # LAMMPS pair gran/hooke/history
kn = 1.0
kt_over_kn = 0.2857142857142857 # 2/7
en = $en                        # gamma_n derived for a head-on pair of unit grains
mu = 0.5

[run]
dt = 0.02                       # about t_c/100
shear_rate = 1e-3               # fix deform xz erate 1e-3 remap v flip yes
method = "deform"
# The paper shears a strain of 200 before recording. 5 is a choice: the preparation only
# has to forget the initial state, and the stress and coordination number of dense
# sheared packings settle within a strain of a few units; it saves nearly half of the
# run (195 of 400 strain units). Both are recorded per frame: check that they have
# settled, and set 200 to match the paper exactly.
prep_strain = 5.0
prod_strain = 200.0             # as in the paper
snapshot_every = 500            # a frame every strain 0.01
checkpoint_every = 100000       # strain 2
skin = 0.2
seed = 1

[record]                        # positions and image flags are always recorded
velocity = true
angular_velocity = false
force = false
contacts = true
stress = true
nonaffine = false
TOML
  done
done

cat >demo.toml <<'TOML'
# The README's demo: a small, fast box of the paper's phi = 0.57, e_n = 0.7 state point,
# sheared five times faster than the paper through strain 20 (20 flips), long enough
# for the MSD to turn diffusive (strain > 1) with five blocks of strain 4 for the errors.
# About 550 grains, 220000 steps, 800 frames: about ten seconds on one core.
# Written by datasets/scenes/make_scenes.sh; fields and units: docs/scenes.md.
name = "demo"

[box]
L = 8.0

[particles]
phi = 0.57
diameter = { min = 0.9, max = 1.1 }
density = 1.909859317102744     # 6/pi: a grain of diameter 1 has mass 1

[contact]
kn = 1.0
kt_over_kn = 0.2857142857142857 # 2/7
en = 0.7
mu = 0.5

[run]
dt = 0.02
shear_rate = 0.005
method = "deform"
prep_strain = 2.0               # 20000 steps
prod_strain = 20.0              # 200000 steps
snapshot_every = 250            # a frame every strain 0.025
checkpoint_every = 0            # only on SIGINT/SIGTERM
skin = 0.2
seed = 1

[record]
velocity = true
angular_velocity = false
force = false
contacts = true
stress = true
nonaffine = false
TOML
