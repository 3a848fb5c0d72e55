"""Safety of the operator: a cancel in the middle of a run, undo after a run, running twice,
modifiers, an object without UVs, an object from a linked library, an exception in the worker,
where the core is loaded from, where files are written, and no network. Headless in both runtimes;
the modal path (worker thread, ESC, undo in the window) is also checked by gui_modal.py."""
import os
import socket
import sys
import tempfile

import bpy
import numpy as np
import pytest

from conftest import FAST, KIND, ROOT, active, enable_addon, disable_addon, make_sample_image, mesh_fingerprint


def configure(scene, image, **overrides):
    settings = scene.surfsynth
    settings.sample_image = image
    for name, value in {**FAST, "levels": 2, "scale": 2.0, **overrides}.items():
        setattr(settings, name, value)
    return settings


def scene_state():
    """Every datablock by name, with each mesh object's geometry fingerprint and visibility."""
    objects = sorted((o.name, o.type, o.hide_get(), mesh_fingerprint(o) if o.type == 'MESH' else None,
                      tuple(m.name for m in o.modifiers)) for o in bpy.data.objects)
    return (objects, sorted(m.name for m in bpy.data.meshes), sorted(m.name for m in bpy.data.materials),
            sorted(i.name for i in bpy.data.images))


def ico(subdivisions=2):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions)
    return active(bpy.context.active_object)


# --- cancel, worker errors, undo, running twice ------------------------------------------------------------------

def test_cancel_in_the_middle_leaves_the_scene_as_it_was(addon, scene, monkeypatch, tmp_path):
    """The progress callback says stop during the sampling of level 1 (after the remesh, the analysis
    and level 0 are done, and after Bake added a UV map): nothing is left, not even the UV map."""
    bpy.ops.mesh.primitive_cylinder_add(vertices=16, end_fill_type='NOTHING', calc_uvs=False)
    obj = active(bpy.context.active_object)
    configure(scene, make_sample_image(), bake=True, bake_size=32, bake_directory=str(tmp_path) + os.sep)
    before = scene_state()
    stages = []

    def stop_at_level_1(self, stage, done, total):
        stages.append(stage)
        return not stage.startswith("level 1/")

    monkeypatch.setattr(addon.operators._StderrProgress, "__call__", stop_at_level_1)
    assert bpy.ops.surfsynth.synthesize() == {'CANCELLED'}  # with a WARNING report
    assert addon.operators.last_run["error_kind"] == "cancelled"
    assert any(s.startswith("level 0/") for s in stages) and stages[-1].startswith("level 1/"), stages
    assert scene_state() == before and len(obj.data.uv_layers) == 0
    assert os.listdir(tmp_path) == []


def test_cancel_during_the_bake_takes_back_the_added_uv_map(addon, scene, monkeypatch, tmp_path):
    """Cancelled after Bake added its UV map (Smart UV Project) to the original: the map goes again."""
    bpy.ops.mesh.primitive_cylinder_add(vertices=16, end_fill_type='NOTHING', calc_uvs=False)
    obj = active(bpy.context.active_object)
    configure(scene, make_sample_image(), bake=True, bake_size=32, bake_directory=str(tmp_path) + os.sep)
    before = scene_state()
    monkeypatch.setattr(addon.operators._StderrProgress, "__call__",
                        lambda self, stage, done, total: not stage.startswith("bake"))
    assert bpy.ops.surfsynth.synthesize() == {'CANCELLED'}
    assert addon.operators.last_run["error_kind"] == "cancelled"
    assert scene_state() == before and len(obj.data.uv_layers) == 0 and os.listdir(tmp_path) == []


def test_an_exception_in_the_core_is_a_report_and_the_scene_is_intact(addon, scene, monkeypatch):
    ico()
    configure(scene, make_sample_image())
    before = scene_state()

    def broken(job, progress):
        raise RuntimeError("simulated failure deep in the core")

    monkeypatch.setattr(addon.synthesis_job, "synthesize", broken)
    with pytest.raises(RuntimeError, match="SurfSynth: internal error .*simulated failure.*system console"):
        bpy.ops.surfsynth.synthesize()
    assert addon.operators.last_run["error_kind"] == "internal"
    assert scene_state() == before


def test_the_worker_thread_hands_its_exception_to_the_main_thread(addon):
    """The modal path's worker (gui_modal.py runs it in a window): an exception raised on the thread is
    kept, not lost or printed, and the value is None."""
    def fail():
        raise ValueError("bad sample")

    worker = addon.operators._Worker(fail)
    worker.start()
    worker.join(10)
    assert not worker.is_alive() and isinstance(worker.error, ValueError) and worker.value is None
    ok = addon.operators._Worker(lambda a: a * 2, 21)
    ok.start()
    ok.join(10)
    assert ok.value == 42 and ok.error is None


def test_undo_after_a_run_takes_it_back(addon, scene):
    sphere = ico()
    name = sphere.name
    configure(scene, make_sample_image())
    bpy.ops.ed.undo_push(message="before SurfSynth")
    before = scene_state()
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert name + ".surfsynth" in bpy.data.objects and bpy.data.objects[name].hide_get()
    bpy.ops.ed.undo_push(message="after SurfSynth")  # in -b nothing pushes steps for scripts
    bpy.ops.ed.undo()
    assert name + ".surfsynth" not in bpy.data.objects
    assert scene_state() == before  # the original shows again, unchanged
    bpy.ops.ed.redo()
    assert name + ".surfsynth" in bpy.data.objects


def test_running_twice_on_two_objects_keeps_both_results(addon, scene):
    a = ico()
    a.name = "First"
    configure(scene, make_sample_image())
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    bpy.ops.mesh.primitive_monkey_add(location=(3, 0, 0))
    b = active(bpy.context.active_object)
    b.name = "Second"
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert {"First.surfsynth", "Second.surfsynth"} <= set(bpy.data.objects.keys())
    # and a third time on the first: replaced, not duplicated
    active(bpy.data.objects["First.surfsynth"])
    count = len(bpy.data.objects)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert len(bpy.data.objects) == count


# --- what is read and what is changed -----------------------------------------------------------------------------

def test_modifiers_the_result_uses_the_evaluated_mesh_and_leaves_them_alone(addon, scene):
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = active(bpy.context.active_object)
    array = cube.modifiers.new("Array", 'ARRAY')
    array.count = 2
    array.relative_offset_displace = (1.5, 0.0, 0.0)  # two cubes with a gap: x spans 5, y and z 2
    bevel = cube.modifiers.new("Bevel", 'BEVEL')
    bevel.width = 0.1
    settings = [(m.name, m.type, m.show_viewport, m.show_render) for m in cube.modifiers]
    configure(scene, make_sample_image())
    before = mesh_fingerprint(cube)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    result = addon.operators.last_run["result"]
    span = np.ptp(result.vertices, axis=0)
    assert abs(span[0] - 5.0) < 0.1 and abs(span[1] - 2.0) < 0.1, span
    assert result.stats["remesh"]["components_in"] == 2
    assert [(m.name, m.type, m.show_viewport, m.show_render) for m in cube.modifiers] == settings
    assert cube.modifiers["Array"].count == 2 and abs(cube.modifiers["Bevel"].width - 0.1) < 1e-6
    assert mesh_fingerprint(cube) == before
    new = bpy.data.objects[cube.name + ".surfsynth"]
    assert len(new.modifiers) == 0  # the result carries the geometry, not the modifiers again


def test_an_object_without_uvs_gets_none_without_bake(addon, scene):
    bpy.ops.mesh.primitive_cylinder_add(vertices=16, calc_uvs=False)
    obj = active(bpy.context.active_object)
    assert len(obj.data.uv_layers) == 0
    configure(scene, make_sample_image())
    before = mesh_fingerprint(obj)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert len(obj.data.uv_layers) == 0 and mesh_fingerprint(obj) == before


@pytest.fixture
def linked_object(scene, tmp_path):
    """An object linked from another .blend: its object and mesh data are read-only here."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    source = bpy.context.active_object
    source.name = source.data.name = "LibrarySphere"
    while source.data.uv_layers:
        source.data.uv_layers.remove(source.data.uv_layers[0])
    path = str(tmp_path / "library.blend")
    bpy.data.libraries.write(path, {source})
    bpy.data.objects.remove(source)
    bpy.data.meshes.remove(bpy.data.meshes["LibrarySphere"])
    with bpy.data.libraries.load(path, link=True) as (data_from, data_to):
        data_to.objects = ["LibrarySphere"]
    obj = data_to.objects[0]
    scene.collection.objects.link(obj)
    assert obj.library is not None and obj.data.library is not None
    yield active(obj), path
    for lib in list(bpy.data.libraries):
        bpy.data.libraries.remove(lib)


def test_linked_object_bake_is_a_clear_error_and_changes_nothing(addon, scene, linked_object, tmp_path):
    obj, path = linked_object
    configure(scene, make_sample_image(), bake=True, bake_size=32, bake_directory=str(tmp_path / "bake") + os.sep)
    before, mtime = scene_state(), os.path.getmtime(path)
    with pytest.raises(RuntimeError, match="linked from the library .*library.blend.*cannot be changed"):
        bpy.ops.surfsynth.synthesize()
    assert addon.operators.last_run["error_kind"] == "input"
    assert scene_state() == before and os.path.getmtime(path) == mtime
    assert not os.path.exists(tmp_path / "bake")


def test_linked_object_without_bake_makes_a_local_result(addon, scene, linked_object):
    obj, path = linked_object
    configure(scene, make_sample_image())
    before, mtime = mesh_fingerprint(obj), os.path.getmtime(path)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    new = bpy.data.objects[obj.name + ".surfsynth"]
    assert new.library is None and new.data.library is None
    assert mesh_fingerprint(obj) == before and os.path.getmtime(path) == mtime


# --- where the core comes from, where files go, no network -------------------------------------------------------

def test_the_native_module_mapped_into_the_process_is_the_addons_own(addon):
    """Every surfsynth native library the process has mapped lives in the add-on's install, even
    with the build tree on sys.path (a stray copy must not win)."""
    installed = os.path.realpath(os.path.dirname(os.path.dirname(addon.__file__)))
    if KIND == "extension":
        installed = os.path.dirname(installed)
    sys.path.insert(0, os.path.join(ROOT, "build", "python"))
    try:
        disable_addon()
        enable_addon()
    finally:
        sys.path.remove(os.path.join(ROOT, "build", "python"))
    with open("/proc/self/maps") as f:
        # address perms offset dev inode path [(deleted): the extension's wheel was unpacked again]
        mapped = {line.split(None, 5)[5].strip().removesuffix(" (deleted)") for line in f if "_core.cpython" in line}
    assert mapped, "the core is not mapped"
    for path in mapped:
        assert os.path.realpath(path).startswith(installed + os.sep), path
    assert "surfsynth._core" not in sys.modules  # the core is only ever <add-on>.native._core


class _Recorder:
    """An audit hook (it cannot be removed, so it is switched on and off) that records writes and
    network use by Python code while it is on."""
    active = None

    @classmethod
    def hook(cls, event, args):
        if cls.active is None:
            return
        if event == "open" and args[1] is not None and any(c in str(args[1]) for c in "wax+"):
            cls.active.append(("open", str(args[0])))
        elif event in ("os.mkdir", "os.rename", "os.remove", "shutil.rmtree"):
            cls.active.append((event, str(args[0])))
        elif event.startswith("socket.") or event in ("urllib.Request", "http.client.connect"):
            cls.active.append((event, repr(args)[:200]))


sys.addaudithook(_Recorder.hook)


def _no_network(*args, **kwargs):
    raise AssertionError("SurfSynth tried to use the network")


def test_files_only_where_the_user_chose_and_no_network(addon, scene, monkeypatch, tmp_path):
    """A bake run (the run that writes a file): the PNG is written in the chosen folder and nothing
    else is written by Python code anywhere; no socket is opened or name looked up."""
    for name in ("connect", "connect_ex", "bind", "sendto"):
        monkeypatch.setattr(socket.socket, name, _no_network)
    monkeypatch.setattr(socket, "getaddrinfo", _no_network)
    monkeypatch.setattr(socket, "create_connection", _no_network)
    chosen = tmp_path / "chosen"
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    bpy.ops.mesh.primitive_cylinder_add(vertices=16, end_fill_type='NOTHING', calc_uvs=False)
    active(bpy.context.active_object)
    configure(scene, make_sample_image(), bake=True, bake_size=32, bake_directory=str(chosen) + os.sep)
    def ours(folder):  # other processes share these folders: look only for names of ours
        return {n for n in os.listdir(folder) if "surfsynth" in n.lower() or "cylinder" in n.lower()}

    temp_before, root_before = ours(tempfile.gettempdir()), ours(ROOT)
    events = []
    _Recorder.active = events
    try:
        assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    finally:
        _Recorder.active = None
    network = [e for e in events if not e[0] in ("open", "os.mkdir", "os.rename", "os.remove", "shutil.rmtree")]
    assert network == [], network
    writes = [e for e in events if e[0] != "open" or not e[1].startswith("/proc/")]
    outside = [e for e in writes if not os.path.realpath(e[1]).startswith(os.path.realpath(chosen))]
    assert outside == [], outside
    assert os.listdir(chosen) == ["Cylinder_surfsynth_baked.png"]
    assert os.listdir(elsewhere) == []
    assert ours(ROOT) == root_before and ours(tempfile.gettempdir()) == temp_before


def test_no_network_while_enabling(addon, monkeypatch):
    monkeypatch.setattr(socket.socket, "connect", _no_network)
    monkeypatch.setattr(socket, "getaddrinfo", _no_network)
    events = []
    _Recorder.active = events
    try:
        disable_addon()
        enable_addon()
    finally:
        _Recorder.active = None
    assert [e for e in events if e[0].startswith("socket.")] == []
