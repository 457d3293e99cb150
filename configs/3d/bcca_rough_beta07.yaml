# The rough-neck experiment in 3D (issue 15): configs/bcca_rough_beta07.yaml with
# collision.dimensions: 3 and nothing else changed but what 3D does not have yet.
# Two 1024-grain 3D BCCA aggregates (spheres, made in space at the neck's rest
# distance 2 R, each turned by a uniformly random rotation), every contact sintered
# to beta = a/R = 0.7 (the 3D neck: torsion spring and break mode included), head-on
# at Vc = 30 m/s, where necks break. A broken neck leaves a spherical cap of
# half-width asin(beta) on each grain at its contact pointer; a new contact whose
# contact point lies in a cap adheres through asperities of radius f R = 0.1 R
# (the 3D rough contact, docs/physics.md "Rough neck in 3D").
# Left out: the 2D config's snapshots observer (in 3D its panels are depth-shaded
# projections, docs/outputs.md; add observers.snapshots for them). Runs the
# default run.max_time (20 000 T_n), or less once its outcome provably cannot
# change (observer `outcome`, docs/physics.md "Stop rule").
seed: 1
scene: collision
collision:
  velocity: 30.0
  dimensions: 3
  aggregates:
    - {generator: bcca, grains: 1024}   # 3D, as the scene is
sinter: {beta: 0.7}
contacts:
  touch: jkr
  models:
    rough: {f: 0.1}
observers:
  energy: {interval: 10}            # T_n between samples of energy.csv
  fragments: {}
  outcome: {}
  necks: {}
