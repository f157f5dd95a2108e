"""python -m tasks.closed_loop model=nominal traj=lemniscate radius=5 speed=1.0"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.closed_loop import run_closed_loop

CONFIG = "closed_loop"  # conf/closed_loop.yaml
BODY = run_closed_loop  # the plain function tests call

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name=CONFIG)
def main(cfg: DictConfig) -> None:
    run_job(cfg, BODY)


if __name__ == "__main__":
    preflight(CONFIG, task=main)
    main()
