# @package _global_
# The ablation's centre: the paper's protocol (conf/protocol/paper.yaml: its data, networks,
# GP and MPC horizon and rate, our MPC weights) with the constant rotor drag as printed at
# the screening's starting sizes, C_D,rotor = -0.1 m/s^2 and C_D = 0.0105 kg/m
# (drag=paper_constant, which the study selects). Every other option here changes one
# factor from it (rotor_cd_large_fuselage_double: two, the second stage).
