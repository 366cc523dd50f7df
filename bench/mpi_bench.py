#!/usr/bin/env python3
"""Distributed rendering figures (a benchmark, not a test): per-rank samples
and balance, bytes each rank holds, and IceT's composite time against image
size, for lamina-mpi on 1, 2 and 4 ranks.

    bench/mpi_bench.py BUILD_DIR [--out FILE.md]

On a 2-core machine the ranks share the cores, so wall-clock time does not
scale; the work per rank and the composite time are what this measures.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
SCENES = [
    ("engine", "ct_engine_256x256x128_u8.vti", os.path.join(ROOT, "examples", "engine.json")),
    ("aneurism", "ct_aneurism_256x256x256_u8.vti", "default"),
]


def lamina_mpi(build, ranks, volume, tf, size, extra=()):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    command = ["mpirun", "-q", "--oversubscribe", "--bind-to", "none", "-np", str(ranks),
               os.path.join(build, "lamina-mpi"), "render", volume, "--tf", tf, "--azimuth", "30",
               "--elevation", "20", "--width", str(size), "--height", str(size), "--json",
               "--out", os.path.join(build, "mpi-bench.png"), *extra]
    result = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return json.loads(result.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build")
    parser.add_argument("--out")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    lines = ["| scene | ranks | samples per rank | max/mean | MB held per rank | render ms (median rank) |",
             "|---|---|---|---|---|---|"]
    for name, file, tf in SCENES:
        volume = os.path.join(DATA, file)
        if not os.path.exists(volume):
            print(f"mpi_bench: {volume} is absent; skipping {name}", file=sys.stderr)
            continue
        for ranks in (1, 2, 4):
            report = lamina_mpi(args.build, ranks, volume, tf, 512, ["--count-samples"])
            samples = [r["samples"] for r in report["per_rank"]]
            held = [r["bytes_read"] / 2**20 for r in report["per_rank"]]
            render = statistics.median(r["render_ms"] for r in report["per_rank"])
            lines.append(f"| {name} | {ranks} | {', '.join(f'{s / 1e6:.2f} M' for s in samples)} | "
                         f"{max(samples) / statistics.mean(samples):.3f} | {max(held):.0f} | {render:.0f} |")
    lines += ["", "| image | ranks | composite ms (median of ranks, median of runs) |", "|---|---|---|"]
    engine = os.path.join(DATA, SCENES[0][1])
    if os.path.exists(engine):
        for size in (512, 1024, 2048):
            for ranks in (2, 4):
                runs = [statistics.median(r["composite_ms"] for r in
                                          lamina_mpi(args.build, ranks, engine, SCENES[0][2], size)["per_rank"])
                        for _ in range(args.repeats)]
                lines.append(f"| {size}^2 | {ranks} | {statistics.median(runs):.0f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
