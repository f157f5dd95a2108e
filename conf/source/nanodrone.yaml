# The nano-drone benchmark's raw flights (see conf/plant/nanodrone.yaml)
_target_: knode_bench.plants.nanodrone_plant.NanodroneSource
root: ${oc.env:KNODE_BENCH_REAL_DATA,data/nanodrone-sysid}
name: nanodrone
