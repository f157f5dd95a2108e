"""python -m tasks.open_loop model=knode traj=lemniscate radius=5 speed=1.25"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.open_loop import run_open_loop

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name="open_loop")
def main(cfg: DictConfig) -> None:
    run_job(cfg, run_open_loop)


if __name__ == "__main__":
    preflight("open_loop")
    main()
