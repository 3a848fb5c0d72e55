"""SURFSYNTH_OT_synthesize: grows the sample's texture on the active mesh object.

In the UI the core runs on a worker thread while a modal timer shows Blender's progress bar and a
status-bar text; ESC cancels and leaves the scene as it was. In background mode (and from scripts
through EXEC_DEFAULT) ``execute()`` runs the same steps synchronously. bpy is only touched on the main
thread: the worker gets plain arrays (synthesis_job.SynthesisJob) and hands back plain results.
"""
import sys
import threading
import time
import traceback

import bpy

from . import bake_target, samples, scene_results, synthesis_job

# What the last run made or why it failed, for scripts such as scripts/synthesize.py: the core's
# result, the bake result, timings and the names of what was created, or {"error": message}.
last_run = {}

_active_runs = set()  # modal runs in flight (their .status is shown in the panel); unregister() cancels them

def phase_fraction(stage, done, total):
    """How far the current phase (synthesis or bake) is, 0..1, from the core's structured stage."""
    return stage.fraction(done, total)


def _finish_message(info, result):
    faces = len(result.faces)
    text = f"SurfSynth: {info['object']} with {faces:,} faces in {result.stats['seconds_total']:.1f} s"
    if "baked_maps" in info:
        text += f"; baked {len(info['baked_maps'])} maps ({', '.join(info['baked_maps'])}) into material slot " \
                f"{info['baked_slot'] + 1}"
    elif "baked_image" in info:
        text += f"; baked {info['baked_image']} into material slot {info['baked_slot'] + 1}"
    return text


class _Worker(threading.Thread):
    """Runs one call off the main thread and keeps its return value or exception."""

    def __init__(self, function, *args):
        super().__init__(daemon=True, name="surfsynth")
        self.function, self.args = function, args
        self.value = self.error = None

    def run(self):
        try:
            self.value = self.function(*self.args)
        except BaseException as exc:  # handed to the main thread, which reports it
            self.error = exc


class _StderrProgress:
    """Progress lines on stderr for background runs, at most one a second per stage."""

    def __init__(self):
        self.last = (None, 0.0)

    def __call__(self, stage, done, total):
        now = time.monotonic()
        if stage != self.last[0] or now - self.last[1] >= 1.0 or done == total:
            percent = 100.0 * phase_fraction(stage, done, total)
            print(f"surfsynth: {percent:5.1f}%  {stage} {done}/{total}", file=sys.stderr, flush=True)
            self.last = (stage, now)
        return True


class SURFSYNTH_OT_synthesize(bpy.types.Operator):
    """Grow the sample's texture on the active mesh object (a new object; the original is kept)"""
    bl_idname = "surfsynth.synthesize"
    bl_label = "Synthesize"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = scene_results.target_object(context)
        if obj is None:
            cls.poll_message_set("Select a mesh object to grow the texture on")
            return False
        if obj.type != 'MESH':
            cls.poll_message_set(f"{obj.name} is not a mesh object")
            return False
        if context.mode != 'OBJECT':
            cls.poll_message_set("Switch to Object Mode first")
            return False
        if _active_runs:
            cls.poll_message_set("SurfSynth is already running (ESC cancels it)")
            return False
        settings = context.scene.surfsynth
        if settings.sample_kind == "IMAGE" and settings.sample_image is None and not settings.sample_path:
            cls.poll_message_set("Pick or open a sample image in the SurfSynth panel")
            return False
        if settings.sample_kind == "MATERIAL_FOLDER" and not settings.material_folder:
            cls.poll_message_set("Choose a material folder in the SurfSynth panel")
            return False
        if settings.sample_kind == "OBJECT_MATERIAL" and settings.source_material is None \
                and samples.own_material(obj) is None:
            cls.poll_message_set(f"{obj.name} has no material to read: pick one in the SurfSynth panel")
            return False
        return True

    # --- synchronous path: background mode and scripts ---------------------------------------------------------

    def execute(self, context):
        job = self._new_job(context)
        if job is None:
            return {'CANCELLED'}
        try:
            if job.options["bake"]:  # first: the synthesis aligns its copies with the bake's texels
                self._prepare_bake(context, job)
            t = time.perf_counter()
            result = synthesis_job.synthesize(job, _StderrProgress() if bpy.app.background else None)
            job.seconds["synthesis"] = time.perf_counter() - t
            baked = None
            if job.options["bake"]:
                t = time.perf_counter()
                baked = synthesis_job.bake(job, result, _StderrProgress() if bpy.app.background else None)
                job.seconds["bake"] = time.perf_counter() - t
            return self._finish(context, job, result, baked)
        except Exception as exc:
            self._undo_changes(job)
            return self._report_failure(exc)

    # --- modal path: the UI --------------------------------------------------------------------------------------

    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        job = self._new_job(context)
        if job is None:
            return {'CANCELLED'}
        if job.options["bake"]:  # first: the synthesis aligns its copies with the bake's texels
            try:
                self._prepare_bake(context, job)
            except Exception as exc:
                self._undo_changes(job)
                return self._report_failure(exc)
        self._job = job
        self._cancel = threading.Event()
        self._progress = (synthesis_job.Stage("starting"), 0, 1)
        self._phase = "synthesis"
        self._result = None
        self.status = "starting"
        self._started = time.perf_counter()
        self._worker = _Worker(synthesis_job.synthesize, job, self._on_progress)
        self._worker.start()
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        _active_runs.add(self)
        return {'RUNNING_MODAL'}

    def _on_progress(self, stage, done, total):  # worker thread: plain data only
        self._progress = (stage, done, total)
        return not self._cancel.is_set()

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._cancel.set()
            self._show_status(context)
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        self._show_status(context)
        if self._worker.is_alive():
            return {'RUNNING_MODAL'}
        worker = self._worker
        seconds = time.perf_counter() - self._started
        if self._cancel.is_set() or isinstance(worker.error, synthesis_job.Cancelled):
            self._end(context)
            self._undo_changes(self._job)
            return self._report_failure(synthesis_job.Cancelled("cancelled"))
        if worker.error is not None:
            self._end(context)
            self._undo_changes(self._job)
            return self._report_failure(worker.error)
        self._job.seconds[self._phase] = seconds
        try:
            if self._phase == "synthesis":
                self._result = worker.value
                if self._job.options["bake"]:
                    self._phase, self._started = "bake", time.perf_counter()
                    self._progress = (synthesis_job.Stage("bake"), 0, 1)
                    self._worker = _Worker(synthesis_job.bake, self._job, self._result, self._on_progress)
                    self._worker.start()
                    return {'RUNNING_MODAL'}
                baked = None
            else:
                baked = worker.value
            self._end(context)
            return self._finish(context, self._job, self._result, baked)
        except Exception as exc:
            self._end(context)
            self._undo_changes(self._job)
            return self._report_failure(exc)

    def cancel(self, context):  # Blender ends the operator (file load, window closed)
        self._cancel.set()
        self._worker.join()
        self._end(context)
        self._undo_changes(self._job)

    def _show_status(self, context):
        stage, done, total = self._progress
        fraction = phase_fraction(stage, done, total)
        text = f"{stage} ({done:,}/{total:,})" if total > 1 else stage
        if self._cancel.is_set():
            text = "cancelling..."
        self.status = f"{100 * fraction:.0f}%: {text}"
        context.window_manager.progress_update(int(1000 * fraction))
        context.workspace.status_text_set(f"SurfSynth {self.status}    ESC to cancel")
        for area in context.screen.areas:  # the panel shows the status too
            if area.type == 'VIEW_3D':
                area.tag_redraw()

    def _end(self, context):
        _active_runs.discard(self)
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        context.workspace.status_text_set(None)

    # --- shared steps (main thread) -----------------------------------------------------------------------------

    def _new_job(self, context):
        try:
            return synthesis_job.SynthesisJob(context, scene_results.target_object(context), context.scene.surfsynth)
        except Exception as exc:
            self._report_failure(exc)
            return None

    def _prepare_bake(self, context, job):
        bake_target.prepare_bake_target(context, job, bpy.data.objects[job.object_name])

    def _undo_changes(self, job):
        """Takes back the only change made before the end: a UV map added for baking."""
        if job.added_uv_map is not None:
            obj = bpy.data.objects.get(job.object_name)
            if obj is not None:
                bake_target.remove_uv_map(obj, job.added_uv_map)
            job.added_uv_map = None

    def _finish(self, context, job, result, baked):
        new, info = scene_results.finish(context, job, result, baked)
        original = bpy.data.objects[job.object_name]
        settings = context.scene.surfsynth
        for obj in context.selected_objects:
            obj.select_set(False)
        context.view_layer.objects.active = new
        new.select_set(True)
        if settings.hide_original:
            original.hide_set(True)
        info["seconds"] = dict(job.seconds)
        last_run.clear()
        last_run.update(result=result, baked=baked, info=info, options=dict(job.options),
                        input_faces=job.input_faces, object_name=job.object_name)
        # What the core could not do (a base that is not 2-colourable, detail the base lost) and what it
        # did to the input (repairs, sample crops) go to the Info log next to the summary.
        for text in info["warnings"]:
            self.report({'WARNING'}, f"SurfSynth: {text}")
        for text in info["notes"]:
            self.report({'INFO'}, f"SurfSynth: {text}")
        self.report({'INFO'}, _finish_message(info, result))
        return {'FINISHED'}

    def _report_failure(self, exc):
        last_run.clear()
        if isinstance(exc, synthesis_job.Cancelled):
            last_run.update(error="cancelled", error_kind="cancelled")
            self.report({'WARNING'}, "SurfSynth: cancelled, nothing was changed")
        elif isinstance(exc, (ValueError, TypeError, MemoryError)):
            last_run.update(error=str(exc), error_kind="input")
            self.report({'ERROR'}, f"SurfSynth: {exc}")
        else:  # a bug: the traceback goes to the console, the user gets one line
            traceback.print_exception(type(exc), exc, exc.__traceback__)
            last_run.update(error=f"internal error ({type(exc).__name__}: {exc})", error_kind="internal")
            self.report({'ERROR'}, f"SurfSynth: {last_run['error']}; details in the system console")
        return {'CANCELLED'}


classes = (SURFSYNTH_OT_synthesize,)


def cancel_running():
    """Unregistering: every run in flight stops and takes back its change (a UV map it added)."""
    for run in list(_active_runs):
        run._cancel.set()
        run._worker.join()
        _active_runs.discard(run)
        try:
            run._undo_changes(run._job)
        except Exception:  # the object may be gone already: nothing left to take back
            pass
