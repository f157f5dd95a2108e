# @package _global_
# Network inputs: the paper's KNODE recipe with the world-frame velocity as its only inputs
# (3 instead of the 16 of [x, u]; outputs, network, data and epochs as printed), as this
# suite's own KNODE variant has. The GP and its data are the centre's.
paper_recipe:
  inputs: [vx, vy, vz]
