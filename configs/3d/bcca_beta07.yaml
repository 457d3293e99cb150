# The source's standard sintered experiment in 3D (issue 15): configs/bcca_beta07.yaml with
# collision.dimensions: 3 and nothing else changed but what 3D does not have yet.
# Two 1024-grain 3D BCCA aggregates (spheres, made in space at the neck's rest distance 2 R,
# each turned by a uniformly random rotation), every contact sintered to beta = a/R = 0.7 and
# every grain shrunk to R' = 0.91 R, head-on at Vc = 10 m/s. The 3D neck adds a torsion
# spring k_tw = pi a^4 G / (2 d) and its break mode (channel break_sintered_twisting,
# count necks_broken_twisting, necks observer key broken_necks.twisting).
# Left out: the 2D config's snapshots observer (in 3D its panels are depth-shaded
# projections, docs/outputs.md; add observers.snapshots for them), so that the
# campaign that runs this config (configs/sweeps/bcca3d.yaml) writes no
# pictures. Runs 20 000 T_n, or less once its outcome provably cannot
# change (observer `outcome`, docs/physics.md "Stop rule").
seed: 1
scene: collision
collision:
  velocity: 10.0            # m/s, relative speed Vc
  impact_parameter: 0.0     # units of R
  gap: 0.5                  # units of R, surface gap at t = 0
  dimensions: 3
  aggregates:
    - {generator: bcca, grains: 1024}   # 3D, as the scene is
    - {generator: bcca, grains: 1024}
sinter:
  beta: 0.7
  shrinkage_law: source
contacts:
  touch: jkr
  models:
    jkr: {xi_c: 2.0e-10}
run:
  max_time: 20000           # T_n, the source's run length
observers:
  energy: {interval: 10}            # T_n between samples of energy.csv
  fragments: {}
  outcome: {interval: 25}     # T_n between checks of the stopping rule
  necks: {}
  contacts: {}
