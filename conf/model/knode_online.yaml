# Online KNODE (#16): model=knode (trained offline, or reused from the cache under its own
# name) flies first, and a learner refits its MLP in flight on the last `window` s of observed
# states every `period` s; the new weights reach the running MPC `delay` s later (simulated
# clock) without recompiling. The learner's settings (model.online.*: period, window,
# stride, steps, lr, bias_lr_scale, delay, start, rule, anchor, layers) and their defaults are
# training/online.py's OnlineSettings; online.start=zero flies the same network with no
# residual until the first update.
defaults:
  - knode_online_schema
  - knode@offline
  - _self_
name: knode_online
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, online"
  mpc_label: "KNODE-MPC, online"
  colour: "tab:brown"
  recipe: "variant"
  differs: >-
    model=knode refined in flight: every period s, Adam steps on the last window s of
    observed states; the weights fly delay s after each update starts (model.online)
