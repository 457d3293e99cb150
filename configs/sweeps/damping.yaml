# What viscoelastic normal damping changes (issue 16, item 4; docs/physics.md,
# "Normal losses"): the source's reference cases of its standard experiment
# (2 x 1024-grain BCCA, xi_c = 2 A, every run to max_time, no snapshot
# pictures: ../validation/bcca_base.yaml),
#   beta 0.7 at Vc = 10 m/s, non-sintered (beta_0 = 0.123) at 10, 30 and 50 m/s,
# five seeds, each without damping (damping_time 0: the same configs, hence
# the same point ids, as those points of configs/validation/bcca.yaml) and
# with it. Seed is the slowest axis.
# damping_time 5e-12 s is a PLACEHOLDER, NOT VERIFIED against the published
# value for ice (Krijt et al. 2013; DustCollider's material files): it was
# chosen without access to them (damping ratio 0.34 at a JKR contact's
# equilibrium, docs/physics.md). Check it, and edit this one number, before
# running. 5 seeds x 4 cases x 2 = 40 runs (the 20 undamped ones are runs of
# the BCCA validation campaign, taken from its store by --reuse). Run (and resume) with
#   grainsim sweep configs/sweeps/damping.yaml --out validation/sensitivity_damping --reuse validation/bcca
# A store named sensitivity* joins the sensitivity table of `grainsim
# validation report` (docs/validation.md, "Sensitivity"): per case, the row
# "contacts.models.jkr.damping_time: 0 -> 5e-12" gives the change of the
# sticking efficiency and of every energy channel (normal_damping among them)
# beside the undamped values, pooled with configs/sweeps/sensitivity.yaml's
# runs (the shared undamped points count once: same ids).
name: sensitivity_damping
description: viscoelastic normal damping off and on, beta 0.7/10 m/s and non-sintered 10, 30, 50 m/s, 5 seeds
base: ../validation/bcca_base.yaml
mode: product
axes:
  seed: [1, 2, 3, 4, 5]
  "sinter.beta, collision.velocity, contacts.models.jkr.damping_time":
    - [0.7,   10, 0.0]
    - [0.7,   10, 5.0e-12]
    - [0.123, 10, 0.0]
    - [0.123, 10, 5.0e-12]
    - [0.123, 30, 0.0]
    - [0.123, 30, 5.0e-12]
    - [0.123, 50, 0.0]
    - [0.123, 50, 5.0e-12]
