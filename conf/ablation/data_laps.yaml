# @package _global_
# Training-data coverage: full laps of the paper's two circles at 1 m/s instead of 8 s arcs:
# 21 s on the 3 m circle (a lap is 2 pi 3 m / 1 m/s = 18.8 s, plus the take-off ramp) and
# 40 s on the 6 m one (a lap: 37.7 s), so every heading is flown. 61 s of data instead of
# 16 s (30 500 samples, 61 batches of 500 an epoch), so 52 epochs: 3172 gradient steps,
# within 1 % of the centre's 3200 (the factor is the coverage, not the optimisation budget).
# GP and KNODE both train on it.
paper_recipe:
  train:
    - {radius: 3.0, speed: 1.0, phase: 0.0, duration: 21.0}
    - {radius: 6.0, speed: 1.0, phase: 0.0, duration: 40.0}
  epochs: 52
