# The rotor-drag term exactly as printed in the paper: a constant body-frame x/y term, at
# the gap analysis's starting sizes (its centre, level base; protocol=paper takes the
# closest sizes it found: paper_closest.yaml).
defaults:
  - drag_schema
  - _self_
_target_: knode_bench.physics.params.DragParams
fuselage_cd: 0.0105   # kg/m
rotor_form: constant
rotor_k: 0.0          # kg/s   (unused by the constant form)
rotor_cd: -0.1        # m/s^2  (D_rotor^B = [C_D,rotor, C_D,rotor, 0]; sign and size our choice)
