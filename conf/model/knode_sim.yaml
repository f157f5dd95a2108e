# model=knode trained on our simulated plant (plant=sim_drag) whatever plant the task flies
# (#15, cross-plant transfer): the same network, data and recipe as model=knode, whose data
# spec flies the task's plant. Flown on plant=rotorpy it is a model judged on a plant it was
# not trained on, beside model=knode trained there.
defaults:
  - knode
  - _self_           # (data.plant: null first, so that sim_drag replaces the task's plant)
  - /plant@data.plant: sim_drag
name: knode_sim
data:
  plant: null
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, trained on sim_drag"
  mpc_label: "KNODE-MPC, trained on sim_drag"
  colour: "tab:cyan"
  recipe: "variant"
  differs: >-
    model=knode with its training flights on plant=sim_drag (our simulated drag) whatever
    the task flies: the cross-plant study flies it on RotorPy
