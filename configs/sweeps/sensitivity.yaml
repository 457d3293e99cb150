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
#   re-contact at 2R), the neck's shear lever at the grains' radii R', and
#   re-contact at the original radii (shrunk grains touch at 2R; only the
#   distance changes: adhesion and inertia stay those of R').
# Seed is the slowest axis: a campaign stopped early has every variant of
# every case at the first seeds. The points at the defaults are the runs of
# configs/validation/bcca.yaml at the same seeds (same configs, same ids):
# --reuse takes them from the BCCA store where that has them done.
# 5 seeds x (10 + 6 + 6) = 110 runs. Run (and resume) with
#   grainsim sweep configs/sweeps/sensitivity.yaml --out validation/sensitivity --reuse validation/bcca
# `grainsim validation report` turns that store into the sensitivity table.
name: sensitivity
description: modelling choices flipped one at a time, beta 0.7/10 m/s and non-sintered 30 and 10 m/s, 5 seeds
base: ../validation/bcca_base.yaml
mode: product
axes:
  seed: [1, 2, 3, 4, 5]
  ? "sinter.beta, collision.velocity, run.max_time, run.dt_factor, contacts.models.jkr.snap_in,
    contacts.models.jkr.sliding_stiffness, grains.inertia, sinter.shrinkage_law, sinter.shear_lever, sinter.recontact"
  : # beta  Vc    max_time dt_factor snap_in     sliding  inertia  shrinkage  shear lever re-contact
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]  # default
    - [0.7,   10, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane, shrunk]
    - [0.7,   10, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  geometric, mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  none,      mid_plane, shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  source,    radius,    shrunk]
    - [0.7,   10, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane, original]
    - [0.123, 30, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]  # default
    - [0.123, 30, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]
    - [0.123, 30, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane, shrunk]
    - [0.123, 30, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane, shrunk]
    - [0.123, 30, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane, shrunk]
    - [0.123, 30, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane, shrunk]
    - [0.123, 10, 20000,   0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]  # default
    - [0.123, 10, 3168,    0.02,     motion,     source,  sphere,  source,    mid_plane, shrunk]
    - [0.123, 10, 20000,   0.02,     dissipated, source,  sphere,  source,    mid_plane, shrunk]
    - [0.123, 10, 20000,   0.02,     motion,     wada,    sphere,  source,    mid_plane, shrunk]
    - [0.123, 10, 20000,   0.02,     motion,     source,  disk,    source,    mid_plane, shrunk]
    - [0.123, 10, 20000,   0.01,     motion,     source,  sphere,  source,    mid_plane, shrunk]
