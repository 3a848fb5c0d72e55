#!/usr/bin/env python3
"""The flat protocol of compare_2d.py at several seeds: how much W1, NN7r and copy fraction move with
the seed alone, so that a setting is judged by its mean rather than by seed 1 (one sample's W1 can
vary 2-3x between seeds).

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/seed_spread.py [--data DIR | --samples ...]
        [--seeds 1,2,3] [--set KEY=VALUE ...] [--json OUT.json]

Prints, per sample, each seed's W1 / NN7r / copy fraction and their mean, then the mean over the
samples and the CPU seconds of the synthesis and bake (process time, so other load on the machine
does not count). Nothing is written but --json.
"""
import argparse
import json
import sys
import time

import numpy as np

import compare_2d
from compare_2d import image_metrics


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    compare_2d.data_dir.add_argument(ap)
    ap.add_argument("--samples", nargs="+", default=None, help="image files or directories of them")
    ap.add_argument("--seeds", default="1,2,3", help="comma-separated seeds")
    ap.add_argument("--json", default=None, help="also write the figures here")
    compare_2d.add_set_argument(ap)
    args = ap.parse_args(argv)
    options = compare_2d.parse_settings(ap, args.set)
    seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    report = {"options": options, "seeds": seeds, "samples": {}}
    means, cpu = [], 0.0
    for name, _, sample in compare_2d.find_samples(args):
        figures = []
        for seed in seeds:
            t = time.process_time()
            image, _ = compare_2d.run_surfsynth(sample, "coherent", options, seed=seed)
            cpu += time.process_time() - t
            s = image_metrics.flat_protocol_scores(image, sample)
            figures.append((s["w1"], s["nn7r"], s["copy_fraction"]))
        figures = np.array(figures)
        means.append(figures.mean(axis=0))
        report["samples"][name] = figures.tolist()
        cells = "  ".join("%.2f/%.2f/%.2f" % tuple(f) for f in figures)
        print(f"{name:10s} {cells}   mean %.2f/%.2f/%.2f" % tuple(means[-1]), flush=True)
    mean = np.mean(means, axis=0)
    report["mean"] = mean.tolist()
    report["cpu_seconds"] = cpu
    print(f"mean over {len(means)} samples x {len(seeds)} seeds, W1 / NN7r / copy: %.3f / %.3f / %.3f   "
          f"({cpu:.1f} s CPU)   {options}" % tuple(mean))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
