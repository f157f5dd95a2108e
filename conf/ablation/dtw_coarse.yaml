# @package _global_
# DTW sampling: positions resampled every 50 ms (the MPC's rate) instead of every 10 ms
# before DTW (the paper does not give the rate of the flights it compared). The flights
# and models are the centre's; only the metric changes.
dtw_dt: 0.05            # s
