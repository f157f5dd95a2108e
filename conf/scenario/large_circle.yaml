# @package _global_
# Physical-experiment scenario (Sec. IV-C): circle of radius 1.25 m at 0.5 m/s. Generalisation in radius (Fig. 7).
scenario: large_circle
radius: 1.25
speed: 0.5
