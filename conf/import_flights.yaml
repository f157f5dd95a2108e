# Import recorded flights into the cache as flight logs v2:
#   python -m tasks.import_flights source=nanodrone
defaults:
  - import_flights_schema
  - source: nanodrone
  - _self_

task: import_flights

hydra:
  job:
    chdir: false
  run:
    dir: outputs/${task}/${now:%Y-%m-%d_%H-%M-%S}
