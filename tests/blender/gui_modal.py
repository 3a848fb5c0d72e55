"""The operator's modal path in Blender's real window (run under a virtual X display):
    xvfb-run -a blender --factory-startup --enable-event-simulate --python-exit-code 1 \
        --python gui_modal.py -- ZIP
The worker-thread run finishes through the timer with a result object; undo and redo take it back
and forth; ESC pressed while a run is working cancels it and leaves the scene exactly as it was; an
exception on the worker thread becomes an ERROR report with the scene intact. Exits 0 on success, 1
with a message."""
import io
import os
import sys
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from conftest import FAST, active, enable_addon, make_sample_image, mesh_fingerprint  # noqa: E402

ZIP = sys.argv[sys.argv.index("--") + 1]
TIMEOUT_TICKS = 1200  # 0.1 s each


def view3d_override():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return dict(window=window, screen=window.screen, area=area, region=region)


def click(x, y):
    window = bpy.context.window_manager.windows[0]
    for kind, value in (('MOUSEMOVE', 'NOTHING'), ('LEFTMOUSE', 'PRESS'), ('LEFTMOUSE', 'RELEASE')):
        window.event_simulate(type=kind, value=value, x=x, y=y)


def show_panel():
    """Closes the splash screen and opens the sidebar on the SurfSynth tab (the fourth), so that the
    panel is drawn during the runs; a draw() error shows as a traceback in the log."""
    click(200, 300)
    area = view3d_override()["area"]
    area.spaces[0].show_region_ui = True
    yield
    sidebar = next(r for r in area.regions if r.type == 'UI')
    click(sidebar.x + sidebar.width - 14, sidebar.y + sidebar.height - 175)
    yield


def scene_state():
    return sorted((o.name, o.type) for o in bpy.data.objects), sorted(m.name for m in bpy.data.materials), \
        sorted(i.name for i in bpy.data.images)


class Script:
    def __init__(self):
        self.steps = iter(self.run())

    def tick(self):
        try:
            next(self.steps)
            return 0.1
        except StopIteration:
            print("gui_modal: OK", flush=True)
            os._exit(0)
        except BaseException:
            traceback.print_exc()
            print("gui_modal: FAILED", flush=True)
            os._exit(1)

    def run(self):
        bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
        addon = enable_addon()
        operators = addon.operators
        for obj in list(bpy.data.objects):
            bpy.data.objects.remove(obj)
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3)
        sphere = active(bpy.context.active_object)
        settings = bpy.context.scene.surfsynth
        settings.sample_image = make_sample_image()
        for name, value in FAST.items():
            setattr(settings, name, value)
        with bpy.context.temp_override(**view3d_override()):
            bpy.ops.ed.undo_push(message="test setup")
        yield from show_panel()

        # 1. A run through the modal timer finishes with a result object.
        with bpy.context.temp_override(**view3d_override()):
            assert bpy.ops.surfsynth.synthesize('INVOKE_DEFAULT') == {'RUNNING_MODAL'}
        assert operators._active_runs, "the run did not start in the background"
        for _ in range(TIMEOUT_TICKS):
            yield
            if not operators._active_runs:
                break
        assert not operators._active_runs, "the modal run did not finish in time"
        assert "error" not in operators.last_run, operators.last_run.get("error")
        assert sphere.name + ".surfsynth" in bpy.data.objects
        print(f"gui_modal: modal run made {len(operators.last_run['result'].faces)} faces", flush=True)

        # 2. Undo takes the run back (the original shows again), redo brings it back.
        name = sphere.name
        with bpy.context.temp_override(**view3d_override()):
            bpy.ops.ed.undo()
        yield
        assert name + ".surfsynth" not in bpy.data.objects and not bpy.data.objects[name].hide_get()
        with bpy.context.temp_override(**view3d_override()):
            bpy.ops.ed.redo()
        yield
        assert name + ".surfsynth" in bpy.data.objects
        sphere = bpy.data.objects[name]  # undo reloads the data: old references are stale
        settings = bpy.context.scene.surfsynth
        print("gui_modal: undo and redo", flush=True)

        # 3. Cancelled while working: the scene is as it was (larger settings so it is still running).
        active(bpy.data.objects[sphere.name + ".surfsynth"])  # the result: runs again on its original
        settings.scale = 4.0
        settings.bake = True
        before, fingerprint = scene_state(), mesh_fingerprint(sphere)
        with bpy.context.temp_override(**view3d_override()):
            assert bpy.ops.surfsynth.synthesize('INVOKE_DEFAULT') == {'RUNNING_MODAL'}
        yield
        assert operators._active_runs
        window = bpy.context.window_manager.windows[0]
        window.event_simulate(type='ESC', value='PRESS')  # needs --enable-event-simulate
        window.event_simulate(type='ESC', value='RELEASE')
        for _ in range(TIMEOUT_TICKS):
            yield
            if not operators._active_runs:
                break
        assert not operators._active_runs, "the cancelled run did not end"
        assert operators.last_run.get("error_kind") == "cancelled", operators.last_run
        assert scene_state() == before and mesh_fingerprint(sphere) == fingerprint
        print("gui_modal: ESC cancelled the run, scene unchanged", flush=True)

        # 4. An exception raised on the worker thread reaches the main thread as an ERROR report; the
        # scene stays as it was and the next run works.
        job_module = addon.synthesis_job
        real = job_module.synthesize

        def broken(job, progress):
            progress(job_module.Stage("remesh"), 0, 1)
            raise RuntimeError("simulated failure on the worker thread")

        job_module.synthesize = broken
        console, sys.stderr = sys.stderr, io.StringIO()  # the expected traceback, kept out of the log
        try:
            with bpy.context.temp_override(**view3d_override()):
                assert bpy.ops.surfsynth.synthesize('INVOKE_DEFAULT') == {'RUNNING_MODAL'}
            for _ in range(TIMEOUT_TICKS):
                yield
                if not operators._active_runs:
                    break
        finally:
            job_module.synthesize = real
            printed, sys.stderr = sys.stderr.getvalue(), console
        assert "Traceback" in printed and "simulated failure" in printed, "details go to the console"
        assert not operators._active_runs, "the failed run did not end"
        assert operators.last_run.get("error_kind") == "internal", operators.last_run
        assert "simulated failure on the worker thread" in operators.last_run["error"]
        assert scene_state() == before and mesh_fingerprint(sphere) == fingerprint
        print("gui_modal: worker exception reported, scene unchanged", flush=True)


script = Script()
bpy.app.timers.register(script.tick, first_interval=0.5)
