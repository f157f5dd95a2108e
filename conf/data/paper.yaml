# The paper's simulated training data (Sec. IV-A): circles of 3 m and 6 m at 1 m/s, 8 s each
# (4000 samples at 2 ms), flown with nominal MPC on the true plant; a 4 m circle validates.
defaults:
  - data_schema
  - /mpc@mpc: rti
  - _self_
# (a gap-analysis level may fly other flights: paper_recipe.train, conf/ablation/data_*.yaml)
train: "${oc.create:${oc.select:paper_recipe.train,[{radius: 3.0, speed: 1.0, phase: 0.0, duration: null}, {radius: 6.0, speed: 1.0, phase: 0.0, duration: null}]}}"
validation:
  - {radius: 4.0, speed: 1.0}
