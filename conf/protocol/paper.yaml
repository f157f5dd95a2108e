# @package _global_
# The paper's protocol (Sec. IV-A) where it differs from this suite's defaults: the rotor
# drag exactly as printed, a constant body-frame term D_rotor^B = [C_D,rotor, C_D,rotor, 0]
# beside the quadratic fuselage drag. Everything else the paper prints is already the
# default: the training data (data=paper: 3 m and 6 m circles at 1 m/s, a 4 m circle to
# validate), the networks (model=knode_paper) and the GP (model=gp), RK45 at 2 ms, RK4 in
# the MPC. What the paper leaves open takes the values the gap analysis
# (protocol_ablation*) found closest to the paper's headline numbers, named as such:
# C_D,rotor and C_D from drag=paper_closest (its verdict's closest level); the MPC weights
# stay ours (unit weights, level mpc_unit, were not closer).
#   python -m tasks.closed_loop +protocol=paper model=knode_paper
defaults:
  - override /drag: paper_closest
