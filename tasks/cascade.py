"""python -m tasks.cascade model=cf_knode scenario=large_circle seed=3"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.cascade import run_cascade

CONFIG = "cascade"  # conf/cascade.yaml
BODY = run_cascade  # the plain function tests call

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name=CONFIG)
def main(cfg: DictConfig) -> None:
    run_job(cfg, BODY)


if __name__ == "__main__":
    preflight(CONFIG, task=main)
    main()
