# Training data from the real flights (plant=nanodrone): its train and val splits on the
# quaternion layout, u = [thrust, moments] from the rotor speeds through the vehicle's mixer
# (training/real_data.py). The rows go to the dataset cache only.
defaults:
  - real_data_schema
  - _self_
generator: knode_bench.training.real_data.generate
plant: ${plant}
vehicle: ${vehicle}
fill_repeats: true   # repeated state rows interpolated between their neighbours
