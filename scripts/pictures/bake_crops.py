#!/usr/bin/env python3
"""Two bakes of the same run side by side at 1:1 (a crop of each baked.png), e.g. the flat per-face
bake before and the sample bake after, as written by scripts/synthesize.py --bake SIZE:

    /usr/bin/python3 scripts/pictures/bake_crops.py OUT.png DIR_A DIR_B [--box X Y SIZE] [--labels A B]
"""
import argparse
import pathlib
import sys

from PIL import Image

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
from picture_panels import captioned, side_by_side  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("dirs", nargs=2)
    ap.add_argument("--box", nargs=3, type=int, default=(0, 0, 320), metavar=("X", "Y", "SIZE"))
    ap.add_argument("--labels", nargs=2, default=None)
    args = ap.parse_args(argv)
    x, y, size = args.box
    panels = []
    for i, folder in enumerate(args.dirs):
        image = Image.open(pathlib.Path(folder) / "baked.png").convert("RGB").crop((x, y, x + size, y + size))
        label = args.labels[i] if args.labels else pathlib.Path(folder).name
        panels.append(captioned(image, f"{label}, 1:1"))
    side_by_side(panels).save(args.out, optimize=True)


if __name__ == "__main__":
    main()
