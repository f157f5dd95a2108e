# @package _global_
# Physical-experiment scenario (Sec. IV-C, Fig. 6): the 0.5 m training circle at 0.5 m/s.
scenario: training_circle
radius: 0.5
speed: 0.5
