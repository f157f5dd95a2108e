# @package _global_
# Open-loop window: predictions re-initialised from the true state every 2 s instead of 1 s
# (the paper does not give its window). Open loop only.
window: 2.0             # s
