# The non-sintered reference in 3D (issue 15): configs/bcca_nonsintered.yaml with
# collision.dimensions: 3 and nothing else changed but what 3D does not have yet.
# Two 1024-grain 3D BCCA aggregates (spheres, made in space, each turned by a
# uniformly random rotation) with JKR contacts at the JKR rest distance
# 2R - delta_0, head-on at Vc = 10 m/s; beta = beta_0 = 0.123 (no sinter block).
# Left out: the 2D config's snapshots observer (in 3D its panels are depth-shaded
# projections, docs/outputs.md; add observers.snapshots for them); the run ends
# at max_time (20 000 T_n) or by the stop rule, as the 2D config does. The 3D JKR law adds a twisting
# spring (channel twisting_friction), which the 2D model does not have.
seed: 1
scene: collision
collision:
  velocity: 10.0
  dimensions: 3
  aggregates:
    - {generator: bcca, grains: 1024}   # 3D, as the scene is
contacts:
  touch: jkr
  models:
    jkr: {xi_c: 2.0e-10}
observers:
  energy: {interval: 10}            # T_n between samples of energy.csv
  fragments: {}
  outcome: {}
  contacts: {}
