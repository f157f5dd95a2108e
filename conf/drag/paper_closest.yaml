# The rotor-drag term as printed in the paper (a constant body-frame x/y term, as
# paper_constant.yaml) at the sizes the gap analysis found closest to the paper's headline
# numbers: its verdict's closest level, rotor_cd_mid (conf/ablation/rotor_cd_mid.yaml), the
# smallest worst miss over the six claims (REPORT.md, "Gap analysis"). Named as such: the
# paper gives neither size. protocol=paper selects it; tests/config/test_config.py checks
# that these sizes are one screened level's.
defaults:
  - drag_schema
  - _self_
_target_: knode_bench.physics.params.DragParams
fuselage_cd: 0.0105   # kg/m   (the screening's centre, kept by rotor_cd_mid)
rotor_form: constant
rotor_k: 0.0          # kg/s   (unused by the constant form)
rotor_cd: -0.3        # m/s^2  (rotor_cd_mid; the screening started from -0.1)
