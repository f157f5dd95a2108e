"""python -m tasks.cascade_open_loop model=cf_knode   (plant=recorded 'plant.flights=[...]' for real logs)"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.cascade import run_cascade_open_loop

CONFIG = "cascade_open_loop"  # conf/cascade_open_loop.yaml
BODY = run_cascade_open_loop  # the plain function tests call

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name=CONFIG)
def main(cfg: DictConfig) -> None:
    run_job(cfg, BODY)


if __name__ == "__main__":
    preflight(CONFIG, task=main)
    main()
