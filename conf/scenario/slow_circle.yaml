# @package _global_
# Generalisation in velocity (Sec. IV-C, Fig. 7): the 0.5 m circle at 0.3 m/s (train: 0.5 m/s).
scenario: slow_circle
radius: 0.5
speed: 0.3
