"""``make real-data``: fill data/nanodrone-sysid/ with the nano-drone benchmark's flights.

The only code that fetches data, and only when a user runs it. It copies the files from
``KNODE_BENCH_REAL_DATA`` where that is set, or else clones the upstream repository at its
pinned commit (the flights are stored in git-lfs there: git-lfs must be installed). Either
way every file is checked against the checksums committed beside this module (hashes only:
the flights themselves have no licence and are never committed).

    python -m knode_bench.plants.nanodrone_fetch --out data/nanodrone-sysid
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from knode_bench.plants.nanodrone import DataError, verify

UPSTREAM = "https://github.com/idsia-robotics/nanodrone-sysid-benchmark"
BRANCH = "model_export"
COMMIT = "ac439dbcee386b25ce7ad89562c9a8eb5c696eef"  # 2025-11-25
# upstream folder -> ours, and the committed checksums of each
LAYOUT = {"raw": ("data/real/raw/parquets", "nanodrone_raw.sha256"),
          "processed": ("data/real/processed/train", "nanodrone_processed.sha256")}
HERE = Path(__file__).resolve().parent


def _install(src: dict[str, Path], out: Path) -> None:
    for ours, (_, sums) in LAYOUT.items():
        dest = out / ours
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(HERE / sums, dest / "SHA256SUMS")
        for line in (HERE / sums).read_text().split("\n"):
            if line.strip():
                name = line.split(maxsplit=1)[1].strip()
                if not (src[ours] / name).exists():
                    raise DataError(f"{src[ours] / name} is missing from the source")
                shutil.copyfile(src[ours] / name, dest / name)
        verify(dest)


def _clone(tmp: Path) -> dict[str, Path]:
    if shutil.which("git-lfs") is None:
        raise DataError("git-lfs is not installed: the upstream stores the flights in git-lfs "
                        f"({UPSTREAM}); install it, or set KNODE_BENCH_REAL_DATA to a copy")
    repo = tmp / "upstream"
    for cmd in (["git", "clone", "--branch", BRANCH, UPSTREAM, str(repo)],
                ["git", "-C", str(repo), "checkout", COMMIT],
                ["git", "-C", str(repo), "lfs", "pull"]):
        if subprocess.run(cmd).returncode:
            raise DataError(f"`{' '.join(cmd)}` failed (the flights are in git-lfs upstream)")
    return {ours: repo / up for ours, (up, _) in LAYOUT.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("data/nanodrone-sysid"))
    args = parser.parse_args(argv)
    source = os.environ.get("KNODE_BENCH_REAL_DATA")
    try:
        if source and Path(source).resolve() == args.out.resolve():
            for ours in LAYOUT:
                verify(args.out / ours)
        elif source:
            _install({ours: Path(source) / ours for ours in LAYOUT}, args.out)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                _install(_clone(Path(tmp)), args.out)
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"real flights in {args.out}: checksums verified")
    return 0


if __name__ == "__main__":
    sys.exit(main())
