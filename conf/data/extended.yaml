# The paper's two 8 s circles plus two full laps that cover every heading: r = 2 m at 1 m/s
# and r = 3 m at 1.5 m/s (each 8 s flight of the paper sweeps only 67-134 deg of its circle,
# so a velocity-input residual never sees most directions). See docs/findings.md, "What generalises".
defaults:
  - data_schema
  - /mpc@mpc: rti
  - _self_
train:
  - {radius: 3.0, speed: 1.0}
  - {radius: 6.0, speed: 1.0}
  - {radius: 2.0, speed: 1.0, duration: 14.0}
  - {radius: 3.0, speed: 1.5, duration: 14.0}
validation:
  - {radius: 4.0, speed: 1.0}
