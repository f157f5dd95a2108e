# KNODE as in the paper (Sec. III-D, IV-A): Delta_theta(x, u) on all 16 inputs into all 12
# state derivatives, 2 hidden layers of 64 and 16 tanh units, trained on the 3 m and 6 m
# circles at 1 m/s.
defaults:
  - knode_schema
  - /data@data: paper
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_paper
architecture:
  inputs: [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, thrust, mx, my, mz]
  outputs: [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]
  hidden: [64, 16]
  activation: tanh
training:
  epochs: 200       # 8000 samples: ~25 s here (make bench compares with a 10x longer run)
  batch_size: 500
