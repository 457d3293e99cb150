# Sensitivity of the modelling choices (issue 12, item 5; docs/physics.md,
# "Modelling choices and their options"). Three cases of the source's
# standard experiment (2 x 1024-grain BCCA, xi_c = 2 A, every run to
# max_time, no snapshot pictures: ../validation/bcca_base.yaml):
#   beta 0.7 at Vc = 10 m/s, non-sintered (beta_0 = 0.123) at 30 and 10 m/s;
# per case the default and one choice flipped at a time, with the same five
# seeds (the same aggregate pairs and orientations):
#   run length 3168 T_n (= 20 000 t_c, the length of versions before T_n),
#   snap_in dissipated, sliding stiffness wada, moment of inertia disk,
#   dt_factor 0.01 (half the default time step), and for the sintered case
#   only shrinkage geometric, shrinkage none (grains keep R: broken necks
#   re-contact at 2R) and the neck's shear lever at the grains' radii R'.
# Seed is the slowest axis: a campaign stopped early has every variant of
# every case at the first seeds. The points at the defaults are the runs of
# configs/validation/bcca.yaml at the same seeds (same configs, same ids):
# --reuse takes them from the BCCA store where that has them done.
# 5 seeds x (9 + 6 + 6) = 105 runs. Run (and resume) with
#   grainsim sweep configs/sweeps/sensitivity.yaml --out validation/sensitivity --reuse validation/bcca
# `grainsim validation report` turns that store into the sensitivity table.
name: sensitivity
description: modelling choices flipped one at a time, beta 0.7/10 m/s and non-sintered 30 and 10 m/s, 5 seeds
base: ../validation/bcca_base.yaml
mode: product
axes:
  seed: [1, 2, 3, 4, 5]
  ? "sinter.beta, collision.velocity, run.max_time, run.dt_factor, contacts.models.jkr.snap_in,
    contacts.models.jkr.sliding_stiffness, grains.inertia, sinter.shrinkage_law, sinter.shear_lever"
  : # beta  Vc    max_time dt_factor snap_in     sliding  inertia  shrinkage  shear lever
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane]  # default
    - [0.7,   10, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane]
    - [0.7,   10, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane]
    - [0.7,   10, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane]
    - [0.7,   10, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane]
    - [0.7,   10, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  geometric, mid_plane]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  none,      mid_plane]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  source,    radius]
    - [0.123, 30, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane]  # default
    - [0.123, 30, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane]
    - [0.123, 30, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane]
    - [0.123, 30, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane]
    - [0.123, 30, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane]
    - [0.123, 30, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane]
    - [0.123, 10, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane]  # default
    - [0.123, 10, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane]
    - [0.123, 10, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane]
    - [0.123, 10, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane]
    - [0.123, 10, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane]
    - [0.123, 10, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane]
