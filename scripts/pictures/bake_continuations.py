"""One mesh, one sample, the coherent search with two or more continuations, each baked at 1:1 through
the sample's own pixels: the pictures that show how cuts between copied patches look on a surface.
Runs inside Blender (for its importers and Smart UV Project) on the package built in build/python:

    blender -b --factory-startup --python-exit-code 1 --python scripts/pictures/bake_continuations.py -- \\
        --mesh M.obj|M.off --sample S.png --out DIR [--continuations unfolded framed] [--scale 3] \\
        [--bake 1024] [--seed 1] [--box X Y SIZE] [--variants NAME=JSON ...]

--variants compares any synthesize options instead of continuations: each NAME=JSON is a run named
NAME with the JSON object's keyword arguments (for instance 'picks={"start_patch_area": 0}' 'patches={}').

Writes DIR/<continuation>/baked.png (the whole bake), DIR/crops.png (the --box crop of each, side by
side, 1:1) and DIR/report.json (times, coherence, faces). The add-on's own runs do the same with the
default continuation; this script exists to compare them on the same UV layout.
"""
import argparse
import json
import math
import pathlib
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402
from PIL import Image  # noqa: E402
from picture_panels import captioned, side_by_side  # noqa: E402


def load_object(path):
    """The mesh as a Blender object with a Smart UV Project map (its own UVs are not needed)."""
    vertices, faces = read_mesh(str(path))
    mesh = bpy.data.meshes.new(path.stem)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], [], [tuple(map(int, f)) for f in faces])
    mesh.update()
    obj = bpy.data.objects.new(path.stem, mesh)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    mesh.uv_layers.new(name="bake")
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=0.01)
    bpy.ops.object.mode_set(mode='OBJECT')
    mesh.calc_loop_triangles()
    tris = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    loops = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", loops)
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers["bake"].data.foreach_get("uv", uv)
    return np.asarray(vertices, np.float64), tris.reshape(-1, 3), uv.reshape(-1, 2)[loops].reshape(-1, 3, 2)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--sample", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--continuations", nargs="+", default=["unfolded", "framed"])
    ap.add_argument("--variants", nargs="+", default=None, metavar="NAME=JSON",
                    help="runs named NAME with these synthesize keyword arguments, in place of --continuations")
    ap.add_argument("--scale", type=float, default=3.0)
    ap.add_argument("--bake", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--box", nargs=3, type=int, default=(384, 384, 256), metavar=("X", "Y", "SIZE"))
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    vertices, faces, uvs = load_object(pathlib.Path(args.mesh))
    sample = np.asarray(Image.open(args.sample).convert("RGB"))
    report, panels = {"mesh": args.mesh, "sample": args.sample, "scale": args.scale, "bake": args.bake}, []
    x, y, size = args.box
    runs = [(c, {"continuation": c}) for c in args.continuations]
    if args.variants:
        runs = []
        for item in args.variants:
            name, sep, text = item.partition("=")
            if not sep or not name:
                ap.error(f"--variants needs NAME=JSON, got {item!r}")
            runs.append((name, json.loads(text)))
    for continuation, options in runs:
        t0 = time.perf_counter()
        r = surfsynth.synthesize(vertices, faces, sample, scale=args.scale, seed=args.seed,
                                 uv_target=(vertices, faces, uvs), **options)
        t1 = time.perf_counter()
        b = surfsynth.bake_texture(r, vertices, faces, uvs, size=args.bake)
        t2 = time.perf_counter()
        image = Image.fromarray((np.clip(np.asarray(b.image)[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8))
        (out / continuation).mkdir(exist_ok=True)
        image.save(out / continuation / "baked.png")
        panels.append(captioned(image.crop((x, y, x + size, y + size)), f"{continuation}, 1:1"))
        report[continuation] = {"seconds_synthesis": t1 - t0, "seconds_bake": t2 - t1,
                                "coherence": r.stats["coherence"], "finest_faces": r.stats["finest_faces"]}
        print(f"bake_continuations: {continuation}: {t1 - t0:.1f} s + bake {t2 - t1:.1f} s", flush=True)
    side_by_side(panels).save(out / "crops.png", optimize=True)
    (out / "report.json").write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
