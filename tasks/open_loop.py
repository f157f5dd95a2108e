"""python -m tasks.open_loop model=knode traj=lemniscate radius=5 speed=1.25"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.open_loop import run_open_loop

CONFIG = "open_loop"  # conf/open_loop.yaml
BODY = run_open_loop  # the plain function tests call

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name=CONFIG)
def main(cfg: DictConfig) -> None:
    run_job(cfg, BODY)


if __name__ == "__main__":
    preflight(CONFIG, task=main)
    main()
