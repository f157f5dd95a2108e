# Online KNODE (#16): model=knode (trained offline, or reused from the cache under its own
# name) flies first, and a learner refits its MLP in flight on the last `window` s of observed
# states every `period` s; the new weights reach the running MPC `delay` s later (simulated
# clock) without recompiling (training/online.py). online.start: zero flies the same network
# with no residual until the first update.
defaults:
  - knode_online_schema
  - knode@offline
  - _self_
name: knode_online
online:
  period: 0.5    # s between updates
  window: 2.0    # s of recent flight per update
  stride: 5      # every 5th 2 ms pair: 200 pairs per update
  steps: 20      # Adam steps per update
  lr: 0.01
  delay: 0.5     # s until an update's weights fly (above its compute: make bench)
  start: offline
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, online"
  mpc_label: "KNODE-MPC, online"
  colour: "tab:brown"
  recipe: "variant"
  differs: >-
    model=knode refined in flight: every 0.5 s, 20 Adam steps on the last 2 s of observed
    states; the weights fly 0.5 s after each update starts
