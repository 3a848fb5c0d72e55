#!/usr/bin/env python3
"""surfsynth beside EmbarkStudios/texture-synthesis on the flat protocol
(docs/design.md, "The coherent search"), scored in pixels with surfsynth.image_metrics.

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/compare_2d.py [--data DIR | --samples DIR_OR_FILES...]
        [--out out/compare_2d] [--modes coherent,fast] [--no-embark] [--set KEY=VALUE ...]

Each sample is centre-cropped to a square and Lanczos-resized to 128 x 128. surfsynth synthesizes
on a flat 1 x 1 square (UV = (x, y), levels 4, seed 1, scale 2 sqrt 2: the sample spans half the
square; the UVs given as uv_target, as the add-on gives its bake's) once per search mode and bakes
it at 256 x 256; Embark 0.8.3 makes a 256 x 256 image from the same sample (installed with cargo
when missing). The central 224 x 224 of each output is scored:
W1, NN7r, copy fraction, pixel band-energy ratios, NN7r at 1/2 and 1/4 scale, the repetition
entropy; seconds are wall time (surfsynth: synthesis + bake). Default samples: granite, rust, gravel, marble, burlwood from DATA/textures, DATA given by --data DIR
or $SURFSYNTH_DATA (a procedural sample when no data folder is given or it has none of them).

Writes OUT/table.md, OUT/results.json, OUT/<sample>.png (sample | each surfsynth mode | Embark | the
sample turned 37 degrees, a reference with no synthesis; 1:1), OUT/<sample>_quarter.png (the same,
box-downsampled by 4, as the 1/4-scale NN7r sees them, shown at twice that size),
OUT/all.png (those stacked), OUT/samples/ (the prepared 128 px samples) and OUT/outputs/ (each
output image); prints the table. Exits 1 when a run failed.
"""
import argparse
import json
import math
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np
from PIL import Image

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from surfsynth import image_metrics  # noqa: E402
from picture_panels import captioned, side_by_side, stacked  # noqa: E402
from surface_fixtures import flat_square  # noqa: E402
import data_dir  # noqa: E402

DEFAULT_SAMPLES = ("granite", "rust", "gravel", "marble", "burlwood")  # the README's table
SAMPLE_SIZE = 128
OUTPUT_SIZE = 256
EMBARK_VERSION = "0.8.3"
EMBARK_INSTALL = ["install", "--locked", "texture-synthesis-cli", "--version", EMBARK_VERSION]
PROTOCOL_ARGUMENTS = ("levels", "seed", "scale", "search", "uv_target")  # what --set may not change
MODE_LABELS = {"coherent": "surfsynth coherent", "fast": "surfsynth exact", "exhaustive": "surfsynth exhaustive"}


def log(message):
    print(f"compare_2d: {message}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------- samples

def procedural_sample(size=SAMPLE_SIZE, seed=7):
    """Soft blobs with crisp specks (uint8 RGB): stands in for the shared textures on a fresh clone."""
    rng = np.random.default_rng(seed)
    img = rng.random((size, size))
    for _ in range(6):  # periodic box blurs: blobs a few pixels across, tileable
        img = (img + np.roll(img, 1, 0) + np.roll(img, -1, 0) + np.roll(img, 1, 1) + np.roll(img, -1, 1)) / 5
    img = (img - img.min()) / (img.max() - img.min())
    specks = rng.random((size, size)) < 0.02
    rgb = np.stack([0.25 + 0.6 * img, 0.2 + 0.5 * img, 0.15 + 0.3 * img], axis=2)
    rgb[specks] = (0.95, 0.9, 0.8)
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


def prepare_sample(path):
    """The note's preparation: centre square crop, Lanczos resize to 128 x 128, RGB uint8."""
    with Image.open(path) as im:
        im = im.convert("RGB")
        side = min(im.size)
        left, top = (im.width - side) // 2, (im.height - side) // 2
        im = im.crop((left, top, left + side, top + side))
        if side != SAMPLE_SIZE:
            im = im.resize((SAMPLE_SIZE, SAMPLE_SIZE), Image.LANCZOS)
        return np.asarray(im)


def find_samples(args):
    """[(name, source description, 128 x 128 x 3 uint8)], in the order given."""
    paths = []
    if args.samples:
        for item in args.samples:
            p = pathlib.Path(item)
            if p.is_dir():
                paths.extend(sorted(q for q in p.iterdir() if q.suffix.lower() in (".png", ".jpg", ".jpeg")))
            elif p.is_file():
                paths.append(p)
            else:
                raise SystemExit(f"compare_2d: --samples: {item} is neither a file nor a directory")
        if not paths:
            raise SystemExit("compare_2d: --samples named no image files")
    else:
        textures = data_dir.folder(args.data, "textures")
        if textures is None:
            log(data_dir.missing_note("using a procedural sample"))
            return [("procedural", "procedural (compare_2d.procedural_sample)", procedural_sample())]
        paths = [textures / f"{name}.png" for name in DEFAULT_SAMPLES]
        paths = [p for p in paths if p.is_file()]
        if not paths:
            log(f"none of {', '.join(DEFAULT_SAMPLES)} in {textures}: using a procedural sample")
            return [("procedural", "procedural (compare_2d.procedural_sample)", procedural_sample())]
    return [(p.stem, str(p), prepare_sample(p)) for p in paths]


# ---------------------------------------------------------------------------------------- surfsynth

def run_surfsynth(sample, mode, options=None, seed=1):
    """One synthesis on the flat square and its 256 x 256 bake: (image float32 [0, 1], record).
    options: further keyword arguments of surfsynth.synthesize (--set); seed: the protocol's is 1."""
    vertices, faces, uvs = flat_square()
    t0 = time.perf_counter()
    # The result is baked to the square's own UVs: the synthesis knows them, as the add-on's does.
    r = surfsynth.synthesize(vertices, faces, sample, levels=4, seed=seed, scale=2 * math.sqrt(2), search=mode,
                             uv_target=(vertices, faces, uvs), **(options or {}))
    t1 = time.perf_counter()
    b = surfsynth.bake_texture(r, vertices, faces, uvs, size=OUTPUT_SIZE, margin=0, mode="sample")
    t2 = time.perf_counter()
    image = np.asarray(b.image)
    unfilled = int(np.size(b.filled) - np.count_nonzero(b.filled))
    record = {
        "seconds": t2 - t0,
        "seconds_synthesis": t1 - t0,
        "seconds_bake": t2 - t1,
        "coherence": r.stats.get("coherence"),
        "finest_faces": r.stats.get("finest_faces"),
        "sample_size": r.stats.get("sample_size"),
        "unfilled_texels": unfilled,
        "warnings": list(r.stats.get("warnings", [])),
    }
    if unfilled:
        log(f"{mode}: {unfilled} texels of the bake are not filled")
    return image, record


# ---------------------------------------------------------------------------------------- reference

TURNED_DEGREES = 37  # an orientation no copy of the bank's six (0, 90, 120, 210, 240, 330) has


def run_turned(sample):
    """No synthesis: the sample itself turned by TURNED_DEGREES (bilinear, cropped to its valid
    interior, about 91 px, so scored whole rather than by the protocol's crop). Copies on a remeshed
    surface land at any orientation (the base triangles' own), so this is what NN7r charges any copy
    at an angle outside the bank."""
    t0 = time.perf_counter()
    turned = image_metrics.rotate_valid(sample.astype(np.float64), TURNED_DEGREES)
    return (turned / 255.0).astype(np.float32), {"seconds": time.perf_counter() - t0, "crop": False}


# ---------------------------------------------------------------------------------------- Embark

def embark_binary():
    """Path of texture-synthesis 0.8.3, installing it with cargo when missing; None when impossible."""
    cargo_bin = pathlib.Path.home() / ".cargo" / "bin"
    found = shutil.which("texture-synthesis") or shutil.which("texture-synthesis", path=str(cargo_bin))
    if found:
        return found
    cargo = shutil.which("cargo") or shutil.which("cargo", path=str(cargo_bin))
    if cargo is None:
        log("texture-synthesis is not installed and cargo is not available: Embark is skipped")
        return None
    log(f"texture-synthesis not found: installing it with `cargo {' '.join(EMBARK_INSTALL)}` (a few minutes)")
    subprocess.run([cargo] + EMBARK_INSTALL, check=True, stdout=sys.stderr)
    return shutil.which("texture-synthesis") or shutil.which("texture-synthesis", path=str(cargo_bin))


def run_embark(binary, sample_png, out_png):
    cmd = [binary, "--no-progress", "--seed", "1", "-t", "2", "--out-size", str(OUTPUT_SIZE), "--out", str(out_png),
           "generate", str(sample_png)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    seconds = time.perf_counter() - t0
    with Image.open(out_png) as im:
        image = np.asarray(im.convert("RGB"))
    return image, {"seconds": seconds, "command": " ".join(cmd)}


# ---------------------------------------------------------------------------------------- report

def as_picture(image):
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.clip(np.rint(a.astype(np.float64) * 255), 0, 255).astype(np.uint8)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    return Image.fromarray(a).convert("RGB")


def score_line(run):
    s = run["scores"]
    return f"W1 {s['w1']:.1f} NN7r {s['nn7r']:.1f} copy {s['copy_fraction']:.2f} {run['seconds']:.1f} s"


def cell(run):
    if run is None:
        return "not run"
    if "error" in run:
        return "error: " + run["error"].replace("|", "/")[:80]
    s = run["scores"]
    bands = ", ".join(f"{x:.2f}" for x in s["band_ratios"])
    text = f"{s['w1']:.1f} / {s['nn7r']:.1f} / {s['copy_fraction']:.2f} / {bands} / {run['seconds']:.1f} s"
    if run.get("coherence") is not None:
        text += f" / coh {run['coherence']:.2f}"
    return text


def table(results, methods):
    labels = [label for _, label in methods]
    lines = ["| sample | " + " | ".join(labels) + " |", "|---" * (len(labels) + 1) + "|"]
    for entry in results:
        lines.append(f"| {entry['name']} | " + " | ".join(cell(entry["runs"].get(key)) for key, _ in methods) + " |")
    lines.append("")
    lines.append("| sample | " + " | ".join(labels) + " |")
    lines.append("|---" * (len(labels) + 1) + "|")
    for entry in results:
        lines.append(f"| {entry['name']} | " + " | ".join(scale_cell(entry["runs"].get(key)) for key, _ in methods) + " |")
    lines.append("")
    lines.append("First table, each cell: W1 / NN7r / copy fraction / pixel band-energy ratios (finest first) / seconds "
                 "(surfsynth: synthesis + bake), then coherence where the result reports it. Central 224 x 224 "
                 "of a 256 x 256 output against the 128 x 128 sample, 0..255 units. \"turned\": no synthesis, "
                 f"the sample itself turned {TURNED_DEGREES} degrees (bilinear), scored whole: what the "
                 "rotation bank charges a copy at an orientation outside it. Second table, each cell: NN7r at "
                 "1/1, 1/2 and 1/4 scale (the output and every image of the sample's rotation bank "
                 "box-downsampled alike) / repetition entropy (how evenly the 1/1 matches cover the sample, "
                 "8 x 8 cells; 1 = evenly).")
    return "\n".join(lines) + "\n"


def scale_cell(run):
    if run is None or "error" in run:
        return "-"
    s = run["scores"]
    return " / ".join(f"{x:.2f}" for x in s["nn7r_by_scale"]) + f" / H {s['repetition_entropy']:.2f}"


def quarter_picture(image):
    """The image box-downsampled by 4, as the 1/4 NN7r sees it, shown twice its size (nearest)."""
    values = image_metrics.box_downsample(image_metrics.as_rgb255(image), 4)
    small = Image.fromarray(np.clip(np.rint(values), 0, 255).astype(np.uint8))
    return small.resize((2 * small.width, 2 * small.height), Image.NEAREST)


def panel(image, title, run):
    if image is None:
        image = np.full((OUTPUT_SIZE, OUTPUT_SIZE, 3), 0.5, np.float32)
        detail = run["error"][:40] if run and "error" in run else "not run"
    else:
        detail = score_line(run)
    # Two caption lines: picture_panels.captioned stacks one 16 px strip above the image per call.
    return captioned(captioned(as_picture(image), detail), title)


def add_set_argument(ap):
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a further surfsynth.synthesize argument for the surfsynth runs, VALUE as JSON "
                         "(e.g. --set coarse_passes=5 --set continuation='\"unfolded\"'); repeatable")


def parse_settings(ap, items):
    """The --set items as synthesize keyword arguments (the protocol's own arguments refused)."""
    options = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set needs KEY=VALUE, got {item!r}")
        if key in PROTOCOL_ARGUMENTS:
            ap.error(f"--set {key}: the protocol fixes it ({', '.join(PROTOCOL_ARGUMENTS)})")
        try:
            options[key] = json.loads(value)
        except json.JSONDecodeError:
            options[key] = value  # a bare word: a string
    return options


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    data_dir.add_argument(ap)
    ap.add_argument("--samples", nargs="+", default=None, help="image files or directories of them")
    ap.add_argument("--out", default="out/compare_2d")
    ap.add_argument("--modes", default="coherent,fast", help="surfsynth search modes, comma-separated")
    ap.add_argument("--no-embark", action="store_true", help="skip EmbarkStudios/texture-synthesis")
    ap.add_argument("--no-turned", action="store_true",
                    help=f"skip the reference column: the sample turned {TURNED_DEGREES} degrees, no synthesis")
    add_set_argument(ap)
    args = ap.parse_args(argv)
    options = parse_settings(ap, args.set)
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    out = pathlib.Path(args.out)
    (out / "samples").mkdir(parents=True, exist_ok=True)
    (out / "outputs").mkdir(exist_ok=True)

    samples = find_samples(args)
    methods = [(f"surfsynth-{m}", MODE_LABELS.get(m, f"surfsynth {m}")) for m in modes]
    embark = None
    if not args.no_embark:
        embark = embark_binary()
        methods.append(("embark", f"Embark {EMBARK_VERSION}"))
    if not args.no_turned:
        methods.append(("turned", f"turned {TURNED_DEGREES} deg"))

    results, rows, failed = [], [], False
    for name, source, sample in samples:
        sample_png = out / "samples" / f"{name}.png"
        Image.fromarray(sample).save(sample_png)
        entry = {"name": name, "source": source, "sample_png": str(sample_png), "runs": {}}
        panels = [captioned(captioned(Image.fromarray(sample), f"{SAMPLE_SIZE} px"), f"sample {name}")]
        quarter = [captioned(quarter_picture(sample), "sample")]
        for key, label in methods:
            image = None
            try:
                if key == "embark":
                    if embark is None:
                        raise RuntimeError("texture-synthesis not available")
                    image, run = run_embark(embark, sample_png, out / "outputs" / f"{name}_embark.png")
                elif key == "turned":
                    image, run = run_turned(sample)
                else:
                    image, run = run_surfsynth(sample, key[len("surfsynth-"):], options)
                    as_picture(image).save(out / "outputs" / f"{name}_{key}.png")
                t = time.perf_counter()
                score = image_metrics.flat_protocol_scores if run.pop("crop", True) else image_metrics.scores
                run["scores"] = score(image, sample)
                run["seconds_scoring"] = time.perf_counter() - t
                log(f"{name:10s} {label:20s} {score_line(run)}  (scored in {run['seconds_scoring']:.1f} s)")
            except Exception as exc:  # one failed run must not lose the others
                failed = True
                run = {"error": f"{type(exc).__name__}: {exc}"}
                image = None
                log(f"{name:10s} {label:20s} FAILED {run['error']}")
            entry["runs"][key] = run
            panels.append(panel(image, label, run))
            if image is not None:
                quarter.append(captioned(quarter_picture(image), key))
        rows.append(side_by_side(panels))
        rows[-1].save(out / f"{name}.png")
        side_by_side(quarter).save(out / f"{name}_quarter.png")
        results.append(entry)
    stacked(rows).save(out / "all.png")

    text = table(results, methods)
    (out / "table.md").write_text(text)
    report = {"protocol": {"sample_size": SAMPLE_SIZE, "output_size": OUTPUT_SIZE,
                           "scored": image_metrics.PROTOCOL_CROP, "levels": 4, "seed": 1, "scale": 2 * math.sqrt(2),
                           "modes": modes, "options": options, "embark": None if args.no_embark else EMBARK_VERSION},
              "samples": results}
    (out / "results.json").write_text(json.dumps(report, indent=1))
    print(text)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
