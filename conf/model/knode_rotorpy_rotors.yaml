# The residual that reads the motor states: model=knode_rotorpy's network with the wrench of
# RotorPy's *actual* rotor speeds among its inputs ([vx, vy, vz, thrust, mx, my, mz]; the
# wrench is one-to-one with the four rotor speeds within their limits), trained on those
# (data.inputs: rotors; RotorPy reports them every 2 ms) instead of the MPC's commands held
# over each step. In the motor-aware MPC it reads the predicted rotor speeds; in the 12-state
# MPC, the commanded ones. model=knode_rotorpy reads [vx, vy, vz] only, trained as today.
defaults:
  - knode_rotorpy
  - _self_
name: knode_rotorpy_rotors
architecture:
  inputs: [vx, vy, vz, thrust, mx, my, mz]
  outputs: [vx, vy, vz]
data:
  inputs: rotors
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, trained on RotorPy's rotor speeds"
  mpc_label: "KNODE-MPC, trained on RotorPy's rotor speeds"
  colour: "tab:pink"
  recipe: "variant"
  differs: >-
    model=knode_rotorpy reading the rotors' wrench too (inputs [vx, vy, vz, thrust, mx, my,
    mz]), trained on the wrench of the rotors' actual speeds (data.inputs: rotors), not the
    MPC's commands: a residual that reads the motor states
