# Base config of benchmarks/campaign.py for a tree from before the time unit
# T_n and configs/validation (commits before 0c248e8, such as 265eb3f, the
# landed main when issue 14 was filed): that tree's standard experiment
# (its configs/bcca_beta07.yaml) without snapshot pictures, at the source's
# run length of 20 000 T_n = 126 260 t_c (T_n = 6.313 t_c, grainsim.timestep).
# Times in this file are in t_c, the unit of such a tree.
seed: 1
scene: collision
collision:
  velocity: 10.0
  impact_parameter: 0.0
  gap: 0.5
  aggregates:
    - {generator: bcca, grains: 1024}
    - {generator: bcca, grains: 1024}
sinter:
  beta: 0.7
  shrinkage_law: source
contacts:
  touch: jkr
  models:
    jkr: {xi_c: 2.0e-10}
run:
  max_time: 126260
observers:
  energy: {every: 2000}
  fragments: {}
  outcome: {}
  necks: {}
  contacts: {}
