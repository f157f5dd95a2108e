# Real Crazyflie 2.1 Brushless flights (the nano-drone system-identification benchmark,
# Busetto et al. 2026): read from a path, never copied into the project (no licence).
#   export KNODE_BENCH_REAL_DATA=/path/to/nanodrone-sysid   (or: make real-data)
# Splits by stem or family: the published one (train square, random, chirp = multisine;
# test melon); val null = the last run of each training family.
defaults:
  - nanodrone_schema
  - override /vehicle@_global_.vehicle: crazyflie_brushless   # the vehicle these flights are of
  - _self_
_target_: knode_bench.plants.nanodrone_plant.NanodronePlant
root: ${oc.env:KNODE_BENCH_REAL_DATA,data/nanodrone-sysid}
train: [square, random1, random2, multisine]
val: null
test: [melon]
name: nanodrone
