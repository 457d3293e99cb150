# The first 3D result (issue 15, item 7; docs/3d.md): the source's main cases in 3D.
# Two 1024-grain 3D BCCA aggregates per run (configs/3d/bcca_beta07.yaml),
# non-sintered (beta = 0.123 = beta_0 leaves the contacts JKR) and beta = 0.7,
# at Vc = 10, 30 and 3.2 m/s, five seeds: 30 runs. Points run in the order
# listed, seed-major and 10 m/s first, so a campaign stopped halfway has the
# standard case at the most seeds. A 3D run costs about 8x a 2D one per step
# (docs/performance.md, "The 3D kernel"): about 1 h on one core at this
# machine's usual load, 30 core-hours in all. Run (the same command resumes):
#   grainsim sweep configs/sweeps/bcca3d.yaml --out validation3d/bcca3d --checkpoint-every 500
# The store sits outside validation/, whose 2D figures must not see 3D runs.
name: bcca3d
description: 3D BCCA aggregates, non-sintered and beta 0.7 x Vc 3.2, 10, 30 m/s x 5 seeds
base: ../3d/bcca_beta07.yaml
mode: product
axes:
  "seed, sinter.beta, collision.velocity":
    - [1, 0.123, 10.0]
    - [1, 0.7, 10.0]
    - [1, 0.123, 30.0]
    - [1, 0.7, 30.0]
    - [1, 0.123, 3.2]
    - [1, 0.7, 3.2]
    - [2, 0.123, 10.0]
    - [2, 0.7, 10.0]
    - [2, 0.123, 30.0]
    - [2, 0.7, 30.0]
    - [2, 0.123, 3.2]
    - [2, 0.7, 3.2]
    - [3, 0.123, 10.0]
    - [3, 0.7, 10.0]
    - [3, 0.123, 30.0]
    - [3, 0.7, 30.0]
    - [3, 0.123, 3.2]
    - [3, 0.7, 3.2]
    - [4, 0.123, 10.0]
    - [4, 0.7, 10.0]
    - [4, 0.123, 30.0]
    - [4, 0.7, 30.0]
    - [4, 0.123, 3.2]
    - [4, 0.7, 3.2]
    - [5, 0.123, 10.0]
    - [5, 0.7, 10.0]
    - [5, 0.123, 30.0]
    - [5, 0.7, 30.0]
    - [5, 0.123, 3.2]
    - [5, 0.7, 3.2]
