# @package _global_
# The paper's protocol as the ablation's centre (protocol=paper: constant rotor drag
# C_D,rotor = -0.1 m/s^2, C_D = 0.0105 kg/m, the paper's data, networks and GP, our MPC
# weights). Every other option here changes one factor from it.
