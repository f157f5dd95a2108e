# @package _global_
# Training-data coverage: the paper's two circles (3 m and 6 m at 1 m/s, 8 s each) flown
# twice, from start phases 0 and pi, so the arcs cover about twice the headings (the
# paper's 8 s arcs sweep 67-134 deg of their circles). Twice the samples, so half the
# epochs: the same 3200 gradient steps as the centre (16 batches of 500 x 200 epochs), and
# the factor is the coverage, not the optimisation budget. GP and KNODE both train on it.
paper_recipe:
  train:
    - {radius: 3.0, speed: 1.0, phase: 0.0, duration: null}
    - {radius: 3.0, speed: 1.0, phase: 3.141592653589793, duration: null}
    - {radius: 6.0, speed: 1.0, phase: 0.0, duration: null}
    - {radius: 6.0, speed: 1.0, phase: 3.141592653589793, duration: null}
  epochs: 100
