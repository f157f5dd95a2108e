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
  # (a gap-analysis level may give it others: paper_recipe.inputs, ablation=inputs_velocity)
  inputs: ${oc.create:${oc.select:paper_recipe.inputs,[x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, thrust, mx, my, mz]}}
  outputs: [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]
  hidden: [64, 16]
  activation: tanh
training:
  # 8000 samples (make bench compares a 10x longer run); +train_epochs=N: N epochs (quick runs)
  # paper_recipe.epochs: a data-coverage level's epochs for the same gradient steps
  epochs: ${oc.select:train_epochs,${oc.select:paper_recipe.epochs,200}}
  batch_size: 500
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, paper recipe"
  mpc_label: "KNODE-MPC, paper recipe"
  colour: "tab:purple"
  recipe: "paper"    # the paper's method: the report's first table
  note: >-
    the paper's own KNODE (16 inputs [x, u], 12 outputs, 64-16 tanh, trained on the paper's two 8 s circles only), in the same grids: the reproduction of the paper's method, and the first table above. The variants table shows what our changes to its inputs, outputs and data are worth. The paper-recipe model predicts well near its training arcs but ties the drag to absolute position and heading, which other flights leave.
