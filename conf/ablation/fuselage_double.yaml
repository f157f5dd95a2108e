# @package _global_
# Fuselage drag size: C_D = 0.021 kg/m, twice the centre's 0.0105 kg/m (0.70 m/s^2 instead
# of 0.35 m/s^2 at 1 m/s for the 30 g vehicle). The paper gives no value; this is our search
# range around the centre (x 2), not a published one.
drag:
  fuselage_cd: 0.021    # kg/m
