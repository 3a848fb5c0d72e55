"""Cycles renders of materials grown on a mesh: for each material, the mesh with only the baked base
colour (left) beside the same mesh with every baked map wired (right), the way the add-on leaves it.

    blender -b --factory-startup --python scripts/pictures/render_material.py -- \\
        (--mesh FILE | --primitive monkey|sphere|torus) --materials DIR [DIR...] --out PNG \\
        [--levels N] [--scale S] [--bake SIZE] [--render-size PX] [--render-samples N]

Runs the packaged add-on's operator exactly as scripts/synthesize.py does (dist/ from
scripts/package.sh), once per material, and writes one PNG with a row per material (captioned when
Pillow is there, as in Debian's Blender; else one PNG per material beside OUT).
"""
import argparse
import os
import shutil
import pathlib
import sys
import tempfile

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
sys.path.insert(0, str(script_env.ROOT / "scripts"))
import synthesize as cli  # noqa: E402  (its scene, add-on and preview helpers)


def parse(argv):
    parser = argparse.ArgumentParser(prog="render_material.py")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--mesh")
    source.add_argument("--primitive", choices=cli.PRIMITIVES)
    parser.add_argument("--materials", nargs="+", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--levels", type=int, default=4)
    parser.add_argument("--scale", type=float, default=4.0)
    parser.add_argument("--bake", type=int, default=1024)
    parser.add_argument("--render-size", type=int, default=360)
    parser.add_argument("--render-samples", type=int, default=32)
    return parser.parse_args(argv)


def base_colour_only(obj, uv_name):
    """A copy of `obj` whose material shows only the baked base colour (the same image and UV map)."""
    baked = obj.data.materials[-1]
    image = next(n.image for n in baked.node_tree.nodes
                 if n.type == 'TEX_IMAGE' and n.image and n.image.name.endswith(".base_color"))
    copy = obj.copy()
    copy.data = obj.data.copy()
    material = bpy.data.materials.new(obj.name + " base colour only")
    material.use_nodes = True
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_name
    tree.links.new(uv.outputs["UV"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.6
    copy.data.materials.clear()
    copy.data.materials.append(material)
    for collection in obj.users_collection:
        collection.objects.link(copy)
    return copy


def render_one(args, folder, addon, path, work):
    scene = bpy.context.scene
    cli.empty_scene()
    obj = cli.import_mesh(os.path.abspath(args.mesh)) if args.mesh else cli.add_primitive(args.primitive)
    for o in scene.objects:
        o.select_set(o == obj)
    bpy.context.view_layer.objects.active = obj
    settings = scene.surfsynth
    settings.sample_kind = "MATERIAL_FOLDER"
    settings.material_folder = os.path.abspath(folder)
    settings.levels, settings.scale, settings.max_size = args.levels, args.scale, 1024
    settings.bake, settings.bake_size, settings.bake_directory = True, args.bake, work + os.sep
    settings.hide_original = False
    if 'FINISHED' not in bpy.ops.surfsynth.synthesize():
        raise RuntimeError(addon.operators.last_run.get("error", "the run failed"))
    run = addon.operators.last_run
    bpy.data.objects[run["info"]["object"]].hide_render = True  # the result lies on the same surface
    copy = base_colour_only(obj, obj.data.uv_layers.active.name)
    restore = cli.side_by_side(copy, obj)
    try:
        cli.render_preview(scene, [copy, obj], path, args.render_size, args.render_samples)
    finally:
        restore()
    cli.log(f"{os.path.basename(folder)}: {len(run['result'].faces):,} faces, maps "
            f"{', '.join(run['info']['baked_maps'])}; rendered {path}")


def main():
    args = parse(cli.script_arguments())
    addon, _, addon_folder = cli.enable_addon(None)
    work = tempfile.mkdtemp(prefix="surfsynth-render-")
    try:
        paths = []
        for folder in args.materials:
            path = os.path.join(work, os.path.basename(os.path.normpath(folder)) + ".png")
            render_one(args, folder, addon, path, work)
            paths.append((os.path.basename(os.path.normpath(folder)), path))
        try:
            from PIL import Image, ImageDraw
        except ImportError:
            for name, path in paths:
                shutil.copy(path, os.path.splitext(args.out)[0] + f"_{name}.png")
            return 0
        rows = [Image.open(p).convert("RGB") for _, p in paths]
        caption = 18
        sheet = Image.new("RGB", (max(r.width for r in rows), sum(r.height + caption for r in rows)), "white")
        y = 0
        for (name, _), row in zip(paths, rows):
            ImageDraw.Draw(sheet).text((6, y + 3), f"{name}: baked base colour only (left), every baked map "
                                                   f"(right)", fill="black")
            sheet.paste(row, (0, y + caption))
            y += row.height + caption
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        sheet.save(args.out)
        cli.log(f"wrote {args.out}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
        shutil.rmtree(addon_folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    code = main()
    sys.stderr.flush()
    os._exit(code)
