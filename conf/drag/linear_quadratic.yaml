# Default true-plant drag: quadratic fuselage drag + velocity-proportional rotor drag
# (Torrente et al. 2021). 0.60 m/s^2 at 1 m/s, 0.21 at 0.5 m/s, 1.52 at 1.75 m/s (docs/design.md).
defaults:
  - drag_schema
  - _self_
_target_: knode_bench.physics.params.DragParams
fuselage_cd: 0.0105   # kg/m   (C_D:     0.35 m/s^2 at 1 m/s for m = 0.03 kg)
rotor_form: linear
rotor_k: 0.0075       # kg/s   (k_rotor: 0.25 m/s^2 per m/s, body x/y)
rotor_cd: 0.0         # m/s^2  (unused by the linear form)
