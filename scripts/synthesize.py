"""Headless SurfSynth: grow a sample's texture on a mesh and write the results.

    blender -b --factory-startup --python scripts/synthesize.py -- \\
        (--mesh FILE | --primitive monkey|sphere|torus) (--sample IMAGE | --material DIR) \\
        [--levels N] [--scale S | --sample-width W] [--seed N] [--search coherent|fast|exhaustive] \\
        [--bake SIZE [--bake-mode sample|faces]] --out DIR

Also runs under the `bpy` module (Blender 4.2 from PyPI): python scripts/synthesize.py --mesh ...
Writes DIR/result.blend, DIR/render.png (a small Cycles preview of the result), DIR/report.json
(parameters, face counts, timings, metrics, notes) and, with --bake, DIR/baked.png; with --material
and --bake, DIR/baked_<map>.png for each map of the material (base_color, roughness, metallic,
normal, height, ao and extra maps by their names) and a material wired with them. It runs the
packaged add-on (dist/surfsynth-legacy-<ver>.zip from scripts/package.sh, or --addon ZIP) through its
operator, exactly as the panel does. Progress goes to stderr. Bad input: one line on stderr, exit 2.
"""
import argparse
import glob
import json
import math
import os
import platform
import shutil
import sys
import tempfile
import time
import zipfile

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PRIMITIVES = ("monkey", "sphere", "torus")
SEARCH_MODES = ("coherent", "fast", "exhaustive")  # checked against the add-on's (the core's) once it is enabled
BAKE_MODES = ("sample", "faces")
MESH_FORMATS = (".obj", ".ply", ".stl", ".off")
EXIT_BAD_INPUT = 2


class BadInput(Exception):
    """An input problem the user can fix: reported as one line, exit code 2."""


def log(message):
    print(f"surfsynth: {message}", file=sys.stderr, flush=True)


class InternalError(Exception):
    """A failure that is not the user's: one line, exit code 1 (the traceback is in the log above)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of argparse's usage block
        raise BadInput(f"{message} (see --help)")


def parse_arguments(argv):
    parser = _Parser(
        prog="synthesize.py",
        description="Grow an isotropic texture on a mesh from one sample image, headless. "
                    "Run as: blender -b --factory-startup --python scripts/synthesize.py -- OPTIONS",
        epilog="Defaults of --levels, --scale, --seed, --sampling, --search, --max-size and --bake-mode come from "
               "the core; --max-size defaults to the core's size for the search (larger for coherent than for "
               "the exact ones).")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--mesh", metavar="FILE", help="mesh file: " + ", ".join(MESH_FORMATS))
    source.add_argument("--primitive", choices=PRIMITIVES, help="a built-in Blender mesh instead of a file")
    sample = parser.add_mutually_exclusive_group(required=True)
    sample.add_argument("--sample", metavar="IMAGE", help="sample image (PNG, JPEG, ...)")
    sample.add_argument("--material", metavar="DIR",
                        help="a folder of PBR maps of one material (ambientCG or Poly Haven names) instead of --sample")
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder (created if missing)")
    parser.add_argument("--levels", type=int, help="pyramid levels")
    density = parser.add_mutually_exclusive_group()
    density.add_argument("--scale", type=float, help="copies of the sample across the bounding-box diagonal")
    density.add_argument("--sample-width", type=float, metavar="W",
                         help="the sample's width on the object in scene units (instead of --scale)")
    parser.add_argument("--height-weight", type=float, metavar="W",
                        help="with --material: the height map's weight in the matching (default: the core's)")
    parser.add_argument("--normal-convention", choices=("gl", "dx"),
                        help="with --material: the convention of a normal map whose file name does not say it")
    parser.add_argument("--features", choices=("auto", "edges", "off"),
                        help="sharp edges kept sharp: auto (by --feature-angle, plus edges marked sharp or creased), "
                             "edges (the marked ones only) or off; default auto")
    parser.add_argument("--feature-angle", type=float, metavar="DEG",
                        help="with --features auto: faces meeting at more than this angle make a sharp edge "
                             "(default: the core's 40)")
    parser.add_argument("--seed", type=int, help="random seed")
    parser.add_argument("--sampling", help="sampling mode (penalized or greedy)")
    parser.add_argument("--search", choices=SEARCH_MODES,
                        help="coherent (crisp patches, fast), fast (the paper's exact penalized match) or exhaustive "
                             "(the same by a full scan, slowest); default: the core's")
    parser.add_argument("--max-size", type=int, metavar="PX",
                        help="sample downsized to at most PX per side (0 = keep; default: the search's)")
    parser.add_argument("--bake", type=int, metavar="SIZE", default=0,
                        help="also bake a SIZE x SIZE image on the mesh's UV map (DIR/baked.png)")
    parser.add_argument("--bake-mode", choices=BAKE_MODES,
                        help="sample (the sample's own pixels, crisp) or faces (flat face colours); "
                             "default: the core's")
    parser.add_argument("--margin", type=int, metavar="PX", help="bake margin in texels")
    parser.add_argument("--render-size", type=int, default=320, metavar="PX", help="preview size (default 320)")
    parser.add_argument("--render-samples", type=int, default=16, metavar="N", help="Cycles samples (default 16)")
    parser.add_argument("--no-metrics", action="store_true", help="skip the quality metrics in report.json")
    parser.add_argument("--addon", metavar="ZIP", help="the add-on: a legacy zip, or an extension zip in Blender 4.2+ (default: the newest legacy zip in dist/)")
    args = parser.parse_args(argv)
    if args.mesh is not None:
        if not os.path.isfile(args.mesh):
            raise BadInput(f"--mesh: no such file: {args.mesh}")
        if os.path.splitext(args.mesh)[1].lower() not in MESH_FORMATS:
            raise BadInput(f"--mesh: unsupported format {args.mesh!r}; use one of {', '.join(MESH_FORMATS)}")
    if args.sample is not None and not os.path.isfile(args.sample):
        raise BadInput(f"--sample: no such file: {args.sample}")
    if args.material is not None and not os.path.isdir(args.material):
        raise BadInput(f"--material: no such folder: {args.material}")
    if args.height_weight is not None and args.material is None:
        raise BadInput("--height-weight needs --material")
    if args.normal_convention is not None and args.material is None:
        raise BadInput("--normal-convention needs --material")
    if args.feature_angle is not None and not 0 < args.feature_angle < 180:
        raise BadInput(f"--feature-angle must be between 0 and 180 degrees, got {args.feature_angle}")
    if args.feature_angle is not None and args.features not in (None, "auto"):
        raise BadInput("--feature-angle needs --features auto")
    if args.sample_width is not None and not args.sample_width > 0:
        raise BadInput(f"--sample-width must be a positive length, got {args.sample_width}")
    if args.bake and not 16 <= args.bake <= 16384:
        raise BadInput(f"--bake: the size must be between 16 and 16384 texels, got {args.bake}")
    if args.bake_mode is not None and args.material is not None:
        raise BadInput("--bake-mode does not apply to --material: every map is read through the copies' coordinates")
    if args.bake_mode is not None and not args.bake:
        raise BadInput("--bake-mode needs --bake SIZE")
    if not 16 <= args.render_size <= 4096:
        raise BadInput(f"--render-size must be between 16 and 4096, got {args.render_size}")
    if args.render_samples < 1:
        raise BadInput(f"--render-samples must be at least 1, got {args.render_samples}")
    return args


def script_arguments():
    """Arguments after "--" (blender ... --python synthesize.py -- ARGS), or all of them when run by a
    Python that has the bpy module (python synthesize.py ARGS)."""
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1:]
    return sys.argv[1:] if sys.argv and sys.argv[0].endswith(".py") else []


# --- the add-on ----------------------------------------------------------------------------------------------

def enable_addon(zip_path):
    """Enables the packaged add-on strictly (a failing register() is an error, unlike `blender
    --addons`). A legacy zip is unpacked into a temporary folder on sys.path; an extension zip
    (Blender 4.2+) is installed as Blender installs one, wheels included, into a temporary local
    repository that is removed afterwards. Returns (module, zip path, cleanup)."""
    import addon_utils

    if zip_path is None:
        found = sorted(glob.glob(os.path.join(ROOT, "dist", "surfsynth-legacy-*.zip")), key=os.path.getmtime)
        if not found:
            raise BadInput("no packaged add-on in dist/: run scripts/package.sh first (or pass --addon ZIP)")
        zip_path = found[-1]
    if not os.path.isfile(zip_path):
        raise BadInput(f"--addon: no such file: {zip_path}")
    try:
        with zipfile.ZipFile(zip_path) as z:
            is_extension = "blender_manifest.toml" in z.namelist()
    except zipfile.BadZipFile:
        raise BadInput(f"--addon: {zip_path} is not a zip file") from None

    def fail(exc):
        raise exc

    folder = tempfile.mkdtemp(prefix="surfsynth-addon-")
    if is_extension:
        if bpy.app.version < (4, 2, 0):
            raise BadInput(f"--addon: {zip_path} is an extension (Blender 4.2 and later); Blender "
                           f"{bpy.app.version_string} takes the legacy zip (dist/surfsynth-legacy-*.zip)")
        repos = bpy.context.preferences.extensions.repos
        repo = repos.new(name="SurfSynth CLI", module="surfsynth_cli", custom_directory=folder, source='USER')
        result = bpy.ops.extensions.package_install_files(filepath=os.path.abspath(zip_path), repo=repo.module,
                                                          enable_on_install=False)
        if result != {'FINISHED'}:
            raise RuntimeError(f"Blender did not install the extension {zip_path}")
        name = f"bl_ext.{repo.module}.surfsynth"

        def cleanup():  # the add-on stays loaded until the process ends; its files and repository go
            repos.remove(repo)
            shutil.rmtree(folder, ignore_errors=True)
    else:
        with zipfile.ZipFile(zip_path) as z:
            z.extractall(folder)
        sys.path.insert(0, folder)
        name = "surfsynth"

        def cleanup():
            shutil.rmtree(folder, ignore_errors=True)
    module = addon_utils.enable(name, default_set=False, handle_error=fail)
    if module is None:
        raise RuntimeError(f"the add-on in {zip_path} did not enable")
    if getattr(module, "CORE_ERROR", None):
        raise BadInput(module.CORE_ERROR)
    return module, zip_path, cleanup


# --- scene ---------------------------------------------------------------------------------------------------

def _operator_exists(category, name):
    try:
        getattr(getattr(bpy.ops, category), name).get_rna_type()
        return True
    except (AttributeError, KeyError, RuntimeError):
        return False


def _read_off(path):
    """Object File Format (as in CGAL's data sets): OFF, counts, vertices, polygons."""
    words = []
    with open(path) as f:
        for line in f:
            words.extend(line.split("#", 1)[0].split())
    if not words or not words[0].endswith("OFF"):
        raise BadInput(f"--mesh: {path} is not an OFF file")
    try:
        nv, nf = int(words[1]), int(words[2])
        values = words[4:]
        vertices = [tuple(map(float, values[3 * i:3 * i + 3])) for i in range(nv)]
        faces, at = [], 3 * nv
        for _ in range(nf):
            n = int(values[at])
            faces.append(tuple(int(x) for x in values[at + 1:at + 1 + n]))
            at += 1 + n
    except (ValueError, IndexError):
        raise BadInput(f"--mesh: {path} is not a valid OFF file") from None
    # Checked here: Blender's mesh.validate() would silently drop such faces or zero such coordinates.
    for i, p in enumerate(vertices):
        if not all(math.isfinite(c) for c in p):
            raise BadInput(f"--mesh: {path}: vertex {i} has a NaN or infinite coordinate")
    for i, face in enumerate(faces):
        bad = [v for v in face if not 0 <= v < nv]
        if bad:
            raise BadInput(f"--mesh: {path}: face {i} refers to vertex {bad[0]}, outside 0..{nv - 1}")
    mesh = bpy.data.meshes.new(os.path.splitext(os.path.basename(path))[0])
    mesh.from_pydata(vertices, [], faces)
    mesh.validate()
    obj = bpy.data.objects.new(mesh.name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return [obj]


def import_mesh(path):
    ext = os.path.splitext(path)[1].lower()
    before = set(bpy.data.objects)
    if ext == ".off":
        _read_off(path)
    else:
        importers = {".obj": [("wm", "obj_import"), ("import_scene", "obj")],
                     ".ply": [("wm", "ply_import"), ("import_mesh", "ply")],
                     ".stl": [("wm", "stl_import"), ("import_mesh", "stl")]}[ext]
        for category, name in importers:
            if _operator_exists(category, name):
                try:
                    getattr(getattr(bpy.ops, category), name)(filepath=path)
                except RuntimeError as exc:
                    raise BadInput(f"--mesh: cannot read {path}: {str(exc).strip()}") from None
                break
        else:
            raise BadInput(f"--mesh: this Blender has no importer for {ext}")
    objects = [o for o in bpy.data.objects if o not in before and o.type == 'MESH']
    if not objects or not any(len(o.data.polygons) for o in objects):
        raise BadInput(f"--mesh: {path} holds no faces")
    if len(objects) > 1:  # one object to synthesize on
        for o in bpy.context.view_layer.objects:
            o.select_set(o in objects)
        bpy.context.view_layer.objects.active = objects[0]
        bpy.ops.object.join()
    return objects[0]


def add_primitive(kind):
    add = {"monkey": lambda: bpy.ops.mesh.primitive_monkey_add(size=2.0),
           "sphere": lambda: bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, segments=48, ring_count=24),
           "torus": lambda: bpy.ops.mesh.primitive_torus_add(major_radius=1.0, minor_radius=0.4)}[kind]
    add()
    obj = bpy.context.active_object
    obj.name = {"monkey": "Suzanne", "sphere": "Sphere", "torus": "Torus"}[kind]
    return obj


def empty_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def load_sample(path):
    try:
        image = bpy.data.images.load(os.path.abspath(path), check_existing=True)
        if image.size[0] == 0 or image.size[1] == 0:
            raise RuntimeError("no pixels")
    except RuntimeError as exc:
        raise BadInput(f"--sample: cannot read {path} as an image ({str(exc).strip()})") from None
    return image


# --- preview render ------------------------------------------------------------------------------------------

CAMERA_DIRECTION = (0.6, -1.6, 0.55)  # from the objects towards the camera: front-right, a little above


def side_by_side(left, right):
    """Moves `right` beside `left` as the preview camera sees them; returns a function that puts it back."""
    import mathutils

    saved = right.matrix_world.copy()
    look = -mathutils.Vector(CAMERA_DIRECTION).normalized()
    across = look.cross(mathutils.Vector((0.0, 0.0, 1.0))).normalized()  # the camera's right
    width = max(left.dimensions) * 1.1
    right.matrix_world = mathutils.Matrix.Translation(across * width) @ left.matrix_world
    bpy.context.view_layer.update()

    def restore():
        right.matrix_world = saved
        bpy.context.view_layer.update()
    return restore


def render_preview(scene, objects, path, size, samples):
    """A small Cycles CPU render of `objects` under a sun and a grey sky, framed from the front-right."""
    import mathutils

    corners = [o.matrix_world @ mathutils.Vector(c) for o in objects for c in o.bound_box]
    centre = sum(corners, mathutils.Vector()) / len(corners)
    radius = 0.8 * max((c - centre).length for c in corners)  # the box's corners are rarely on the surface
    camera_data = bpy.data.cameras.new("SurfSynth Preview")
    camera_data.lens_unit = 'FOV'
    camera_data.angle = math.radians(35.0)
    camera = bpy.data.objects.new("SurfSynth Preview", camera_data)
    scene.collection.objects.link(camera)
    direction = mathutils.Vector(CAMERA_DIRECTION).normalized()
    camera.location = centre + direction * (radius / math.sin(camera_data.angle / 2) * 1.05)
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    camera_data.clip_end = 100 * radius
    scene.camera = camera

    sun_data = bpy.data.lights.new("SurfSynth Sun", 'SUN')
    sun_data.energy = 4.0
    sun_data.angle = math.radians(10.0)
    sun = bpy.data.objects.new("SurfSynth Sun", sun_data)
    sun.rotation_euler = (math.radians(50.0), math.radians(10.0), math.radians(20.0))
    scene.collection.objects.link(sun)
    world = scene.world or bpy.data.worlds.new("SurfSynth World")
    scene.world = world
    world.use_nodes = True
    background = world.node_tree.nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = (0.5, 0.5, 0.53, 1.0)
        background.inputs["Strength"].default_value = 1.0

    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 4
    scene.render.resolution_x = size if len(objects) == 1 else int(round(1.6 * size))  # a pair: wider
    scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = 'Standard'  # sample colours show as they are
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)


# --- main ----------------------------------------------------------------------------------------------------

def run(args):
    os.makedirs(args.out, exist_ok=True)
    out = os.path.abspath(args.out)
    started = time.perf_counter()
    addon, addon_zip, cleanup = enable_addon(args.addon)
    try:
        return _run_with_addon(args, out, addon, addon_zip, started)
    finally:
        cleanup()


def _run_with_addon(args, out, addon, addon_zip, started):
    scene = bpy.context.scene
    empty_scene()
    obj = import_mesh(os.path.abspath(args.mesh)) if args.mesh else add_primitive(args.primitive)
    for o in scene.objects:
        o.select_set(o == obj)
    bpy.context.view_layer.objects.active = obj

    settings = scene.surfsynth
    if args.material is not None:
        settings.sample_kind = "MATERIAL_FOLDER"
        settings.material_folder = os.path.abspath(args.material)
        if args.normal_convention is not None:
            settings.normal_convention = args.normal_convention.upper()
    else:
        settings.sample_image = load_sample(args.sample)
    for name, value in (("search", args.search), ("sampling", args.sampling), ("bake_mode", args.bake_mode)):
        if value is not None:
            modes = [item.identifier for item in settings.bl_rna.properties[name].enum_items]
            if value not in modes:
                raise BadInput(f"--{name.replace('_', '-')} must be one of {', '.join(modes)}, got {value!r}")
            setattr(settings, name, value)
    if args.features is not None:
        settings.features = args.features.upper()
    if args.feature_angle is not None:
        settings.feature_angle = math.radians(args.feature_angle)
    # Without --max-size the sample side is the core's default for the search (as max_size=None is there).
    settings.max_size = addon.defaults.default_max_size_for(settings.search)
    for name, value in (("levels", args.levels), ("scale", args.scale), ("seed", args.seed),
                        ("max_size", args.max_size), ("bake_margin", args.margin), ("sample_width", args.sample_width),
                        ("height_weight", args.height_weight)):
        if value is not None:
            try:
                setattr(settings, name, value)
            except (TypeError, ValueError, OverflowError) as exc:
                raise BadInput(f"--{name.replace('_', '-')}: {exc}") from None
            if abs(getattr(settings, name) - value) > 1e-6 * max(1.0, abs(value)):  # Blender clamps silently
                prop = settings.bl_rna.properties[name]
                raise BadInput(f"--{name.replace('_', '-')} must be between {prop.hard_min:g} and "
                               f"{prop.hard_max:g}, got {value}")
    settings.bake = bool(args.bake)
    if args.bake:
        settings.bake_size = args.bake
    settings.bake_directory = out + os.sep
    settings.hide_original = False

    log(f"{obj.name}: {len(obj.data.polygons):,} faces; sample {args.sample or args.material}; levels {settings.levels}, "
        f"scale {settings.scale:g}, seed {settings.seed}, search {settings.search}, sample size {settings.max_size}"
        + (f"; bake {args.bake} ({settings.bake_mode})" if args.bake else ""))
    # The panel's forecast for these settings, beside what the run then measures (report.json "estimate").
    # Settings it refuses are the operator's to report (exit code 2), not the forecast's.
    try:
        forecast = addon.synthesis_job.estimate(obj, settings, addon.samples.sample_dimensions(settings, obj))
    except (ValueError, TypeError, OSError):
        forecast = None
    try:
        status = bpy.ops.surfsynth.synthesize()
    except RuntimeError:  # the operator's ERROR report, already printed by Blender; last_run has it
        status = {'CANCELLED'}
    run = addon.operators.last_run
    if 'FINISHED' not in status:
        if run.get("error_kind") == "internal":
            raise InternalError(run["error"])
        raise BadInput(run.get("error", "the synthesis did not finish"))
    result, info = run["result"], run["info"]
    new = bpy.data.objects[info["object"]]
    seconds = dict(info["seconds"], attribute_write=info["seconds_attribute"],
                   result_object=info["seconds_result_object"])
    if "seconds_baked_image" in info:
        seconds["baked_image_save"] = info["seconds_baked_image"]

    files = {}
    maps = None
    if args.bake and "baked_maps" in info:  # a material: baked_<map>.png each
        maps = {}
        for name, baked_map in info["baked_maps"].items():
            path = os.path.join(out, f"baked_{name}.png")
            image = bpy.data.images[baked_map["image"]]
            os.replace(baked_map["path"], path)
            image.filepath = path
            files[f"baked_{name}"] = path
            material = run["result"].material
            maps[name] = {"file": path, "size": baked_map["size"], "channels": baked_map["channels"],
                          "bit_depth": baked_map["bits"], "input_bit_depth": material.bit_depths.get(name),
                          "input_size": list(material.sizes.get(name, ())), "input": material.paths.get(name)}
    elif args.bake:
        baked_path = os.path.join(out, "baked.png")
        image = bpy.data.images[info["baked_image"]]
        os.replace(info["baked_path"], baked_path)
        image.filepath = baked_path
        files["baked"] = baked_path

    metrics = None
    if not args.no_metrics:
        t = time.perf_counter()
        metrics = addon.synthesis_job.metrics(result)
        seconds["metrics"] = time.perf_counter() - t

    log("rendering the preview")
    t = time.perf_counter()
    files["render"] = os.path.join(out, "render.png")
    if args.bake:  # the result on the left, the original with its baked texture beside it
        restore = side_by_side(new, obj)
        try:
            render_preview(scene, [new, obj], files["render"], args.render_size, args.render_samples)
        finally:
            restore()
    else:
        obj.hide_render = True  # the original lies on the same surface
        render_preview(scene, [new], files["render"], args.render_size, args.render_samples)
    seconds["render"] = time.perf_counter() - t

    files["blend"] = os.path.join(out, "result.blend")
    t = time.perf_counter()
    bpy.ops.wm.save_as_mainfile(filepath=files["blend"], compress=True)
    seconds["save_blend"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - started

    stats = result.stats
    report = {
        "parameters": {
            "mesh": os.path.abspath(args.mesh) if args.mesh else None, "primitive": args.primitive,
            "sample": os.path.abspath(args.sample) if args.sample else None,
            "material": os.path.abspath(args.material) if args.material else None,
            "levels": settings.levels, "scale": result.stats.get("scale") or settings.scale,
            "sample_width": args.sample_width, "height_weight": settings.height_weight if args.material else None,
            "seed": settings.seed, "sampling": settings.sampling, "search": settings.search,
            "max_size": settings.max_size, "bake_size": args.bake or None,
            "bake_margin": settings.bake_margin if args.bake else None,
            "bake_mode": settings.bake_mode if args.bake else None,
            "render_size": args.render_size, "render_samples": args.render_samples,
        },
        "faces": {
            "input_polygons": len(obj.data.polygons), "input_triangles": run["input_faces"],
            "base": stats.get("base_faces"), "per_level": list(stats.get("face_counts", [])),
            "finest": len(result.faces),
        },
        "seconds": seconds,
        "estimate": {"panel_seconds": forecast["seconds"], "panel_megabytes": forecast["megabytes"],
                     "measured_synthesis_seconds": seconds.get("synthesis"),
                     "measured_over_panel": round(seconds["synthesis"] / max(forecast["seconds"], 1e-9), 2)
                     if seconds.get("synthesis") else None} if forecast else None,
        "seconds_core_by_stage": stats.get("seconds_by_stage", {}),
        "metrics": metrics,
        "notes": list(info["notes"]),  # the add-on's (seam closing) and the core's
        "warnings": list(info["warnings"]),
        "remesh": stats.get("remesh"),
        "sample_size": stats.get("sample_size"),
        "upsample_mode": stats.get("upsample_mode"),
        "search": stats.get("search"),
        "coherence": stats.get("coherence"),  # share of finest interior edges whose two faces continue one copy
        "bake": None if run["baked"] is None else {
            "uv_map": info.get("added_uv_map") or obj.data.uv_layers.active.name,
            "uv_map_added": info.get("added_uv_map") is not None,
            "stats": dict(getattr(run["baked"], "stats", {}) or {}),
        },
        "maps": maps,
        "material": result.stats.get("material"),
        "result_object": new.name,
        "files": files,
        "versions": {"blender": bpy.app.version_string, "surfsynth": addon.defaults.core_version(),
                     "python": platform.python_version(), "addon_zip": addon_zip},
    }
    files["report"] = os.path.join(out, "report.json")
    with open(files["report"], "w") as f:
        json.dump(report, f, indent=2, default=_json_default)
    log(f"{len(result.faces):,} faces in {seconds['total']:.1f} s; wrote {', '.join(sorted(files))} to {out}")
    return 0


def _json_default(value):
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)


def main():
    try:
        args = parse_arguments(script_arguments())
        return run(args)
    except BadInput as exc:
        print(f"synthesize.py: error: {exc}", file=sys.stderr, flush=True)
        return EXIT_BAD_INPUT
    except InternalError as exc:
        print(f"synthesize.py: {exc}", file=sys.stderr, flush=True)
        return 1


if __name__ == "__main__":
    code = main()
    if code:
        sys.stderr.flush()
        os._exit(code)  # Blender turns SystemExit from --python scripts into a traceback and exit 0/1
