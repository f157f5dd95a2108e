"""python -m tasks.import_flights source=nanodrone"""

import hydra
from omegaconf import DictConfig

from knode_bench.config.cli import preflight
from knode_bench.config.schema import register_configs
from knode_bench.experiments.jobs import run_job
from knode_bench.experiments.import_flights import run_import

CONFIG = "import_flights"  # conf/import_flights.yaml
BODY = run_import  # the plain function tests call

register_configs()


@hydra.main(version_base="1.3", config_path="../conf", config_name=CONFIG)
def main(cfg: DictConfig) -> None:
    run_job(cfg, BODY)


if __name__ == "__main__":
    preflight(CONFIG, task=main)
    main()
