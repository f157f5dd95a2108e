# make reproduce-quick (pipeline --quick): overrides added to every study's command line,
# before its own tiny grid (meta.quick in conf/experiment/<study>.yaml). Read by
# knode_bench.experiments.pipeline; not a Hydra config. The quick run trains its own small
# models (their own training-setup hashes; the paper studies' models are not touched).
lanes: 2   # studies side by side (pipeline --lanes; the full runs take one at a time)
overrides:
  - +train_epochs=2             # every KNODE model: 2 epochs (30-200 in the paper studies)
