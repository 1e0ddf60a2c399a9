"""The command line of the console progress (package docstring): `watch` and `summary`."""

import argparse
import time
from pathlib import Path

import granular.io.progress
from granular.io.progress.summary import summary_lines
from granular.io.progress.watcher import watch


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python -m granular.io.progress", description=granular.io.progress.__doc__.split("\n\n")[0]
    )
    ap.add_argument("mode", choices=("watch", "summary"))
    ap.add_argument("results", type=Path)
    ap.add_argument("--interval", type=float, default=30.0)
    ap.add_argument("--since", type=float, default=None, help="epoch seconds: ignore logs older than this")
    ap.add_argument("--parent", type=int, default=None, help="stop when this process (run.sh) is gone")
    args = ap.parse_args(argv)
    if args.mode == "watch":
        watch(args.results, args.interval, time.time() if args.since is None else args.since, args.parent)
    else:
        print("\n".join(summary_lines(args.results)))


if __name__ == "__main__":
    main()
