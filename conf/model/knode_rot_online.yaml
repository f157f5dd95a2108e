# Online KNODE with an angular part (#16): model=knode_rot (trained offline on the plant
# without the event, or reused from the cache under its own name) refined in flight by the
# same learner as model=knode_online (training/online.py's OnlineSettings, model.online.*).
# Its outputs include the angular-rate derivatives, so it can learn a moment that appears in
# flight (event=motor_loss), which the velocity-only knode_online cannot represent.
defaults:
  - knode_online_schema
  - knode_rot@offline
  - _self_
name: knode_rot_online
display:             # the report's label and colour (no effect on any result)
  label: "KNODE angular, online"
  mpc_label: "KNODE-MPC angular, online"
  colour: "tab:pink"
  recipe: "variant"
  differs: >-
    model=knode_rot refined in flight like model=knode_online: every period s, Adam steps on
    the last window s of observed states (model.online)
