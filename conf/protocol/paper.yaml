# @package _global_
# The paper's protocol (Sec. IV-A) where it differs from this suite's defaults: the rotor
# drag exactly as printed, a constant body-frame term D_rotor^B = [C_D,rotor, C_D,rotor, 0]
# (drag=paper_constant) beside the quadratic fuselage drag. Everything else the paper prints
# is already the default: the training data (data=paper: 3 m and 6 m circles at 1 m/s, a
# 4 m circle to validate), the networks (model=knode_paper) and the GP (model=gp), RK45 at
# 2 ms, RK4 in the MPC. What the paper leaves open (C_D, C_D,rotor, the MPC weights) keeps
# our values; the protocol_ablation study measures how each moves the headline numbers.
#   python -m tasks.closed_loop +protocol=paper model=knode_paper
defaults:
  - override /drag: paper_constant
