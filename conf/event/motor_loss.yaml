# One motor weakens in flight: motor `motor` gives `efficiency` of its commanded thrust from
# `time` on (a chipped propeller), so the vehicle also gets a moment it did not ask for
# (#16: python -m tasks.closed_loop event=motor_loss; plants/events.py).
_target_: knode_bench.plants.events.MotorLoss
time: 8.0         # s
motor: 0
efficiency: 0.95  # 1
