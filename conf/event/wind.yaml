# A steady wind starts in flight: from `time` on, the plant's drag acts on the velocity
# relative to the air (#16: python -m tasks.closed_loop event=wind; plants/events.py).
_target_: knode_bench.plants.events.Wind
time: 8.0                    # s
velocity: [1.0, 0.0, 0.0]    # m/s, world frame (a light breeze, Beaufort 1)
