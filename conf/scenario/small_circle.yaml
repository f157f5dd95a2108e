# @package _global_
# Physical-experiment scenario (Sec. IV-C): circle of radius 0.3 m at 0.5 m/s. Generalisation in radius (Fig. 7).
scenario: small_circle
radius: 0.3
speed: 0.5
