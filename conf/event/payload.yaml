# A payload picked up in flight: the plant's mass grows by `mass` at `time`; the MPC's model
# keeps the old mass (#16: python -m tasks.closed_loop event=payload; plants/events.py).
_target_: knode_bench.plants.events.Payload
time: 8.0      # s
mass: 0.006    # kg (20 % of the 30 g Crazyflie; it lifts ~15 g)
