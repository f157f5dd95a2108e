"""python -m tasks.generate_data   (data=paper | extended)"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.generate_data import run_generate_data

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name="generate_data")
def main(cfg: DictConfig) -> None:
    run_job(cfg, run_generate_data)


if __name__ == "__main__":
    preflight("generate_data")
    main()
