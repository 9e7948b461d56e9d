"""The bake operators.

In a window the bake is modal, like Blender's own render jobs: the export reads one frame per timer
step (Esc cancels), then the solve runs on a worker thread while every event passes through, so the
user can orbit, scrub and work on. Stop ends the solve and keeps the result so far (every shot leaves
a usable answer); Esc or Cancel throws it away and leaves the scene untouched. Results are written
only at the end, in one undo step. Headless (`blender -b`) the operator runs execute(), synchronously.
"""
import threading
import time

import bpy

from . import bake_job, viewing, writeback
from .scene_data import BakeError

TIMER_SECONDS = 0.1
_CANCELLED = "Bake cancelled; nothing was changed"
EXPORT_STEP_SECONDS = 0.05  # read frames for about this long per timer step: Esc and redraws stay prompt

_running = None  # the modal bake in progress (one at a time), for the panel and the Stop/Cancel buttons
_last_outcome = None  # (icon, message, warnings) of the last bake in this session, for the panel


def running_bake():
    """The modal bake in progress, or None."""
    return _running


def last_outcome():
    """How the last bake of this session ended, (icon, message, [warnings]), or None. Reports reach the
    status bar for a moment only, so the panel keeps them."""
    return _last_outcome


def _tell(operator, level, message, warnings=()) -> None:
    global _last_outcome
    for warning in warnings:
        operator.report({'WARNING'}, warning)
    operator.report(level, message)
    _last_outcome = ({'ERROR': 'ERROR', 'WARNING': 'CANCEL'}.get(next(iter(level)), 'CHECKMARK'), message,
                     list(warnings))


def _summary(report) -> str:
    """Baked 40 frames in 12.3 s: 1,350 shots, 1.9 % of the light left unshot."""
    ending = "Stopped early, kept" if report.stopped else "Baked"
    frames = "1 frame" if report.frames == 1 else "%d frames" % report.frames
    seconds = report.export_seconds + report.solve_seconds + report.write_seconds
    return ("%s %s in %.1f s: {:,} shots, %.2g %% of the light left unshot".format(report.shots)
            % (ending, frames, seconds, 100.0 * report.residual))


def _message(error: Exception) -> str:
    """A bake error's own message; anything else is a defect, reported with its type."""
    if isinstance(error, BakeError):
        return str(error)
    return "the bake failed unexpectedly: %s: %s (please report this)" % (type(error).__name__, error)


def _redraw_panels(context) -> None:
    """The sidebar panels show the progress: redraw the 3D viewports' sidebars, not the views (this
    runs at every timer step, and a view may be heavy to draw)."""
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                for region in area.regions:
                    if region.type == 'UI':
                        region.tag_redraw()


class RADIOSITY_OT_bake(bpy.types.Operator):
    """Bake diffuse radiosity for every frame of the range into color attributes. Esc cancels; Stop keeps
    the result so far"""
    bl_idname = "radiosity.bake"
    bl_label = "Bake Animated Radiosity"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if _running is not None:
            cls.poll_message_set("A bake is running")
            return False
        return context.scene is not None and context.mode == 'OBJECT'

    def execute(self, context):
        try:
            report = bake_job.run_bake(context)
        except BakeError as error:
            _tell(self, {'ERROR'}, str(error))
            return {'CANCELLED'}
        _tell(self, {'INFO'}, _summary(report), report.warnings)
        return {'FINISHED'}

    def invoke(self, context, _event):
        global _running
        if bpy.app.background:
            return self.execute(context)
        self._job = bake_job.BakeJob(context, bake_job.settings_from_scene(context.scene))
        self._export = self._job.export_steps()
        self._export_fraction = 0.0
        self._thread = None
        self._error = None
        window_manager = context.window_manager
        window_manager.progress_begin(0, 1000)
        self._timer = window_manager.event_timer_add(TIMER_SECONDS, window=context.window)
        window_manager.modal_handler_add(self)
        _running = self
        self._show_progress(context)
        return {'RUNNING_MODAL'}

    # --- for the panel -------------------------------------------------------------------------

    @property
    def solving(self) -> bool:
        return self._thread is not None

    def status_text(self) -> str:
        return " \u00b7 ".join(self.status_lines())

    def status_lines(self):
        if not self.solving:
            return ["Reading frames: %d %%" % int(100 * self._export_fraction)]
        return self._job.progress.status_parts()

    def stop(self) -> None:
        """Ends the solve at its next shot and writes what it has."""
        if self.solving:
            self._job.stop()

    def cancel_bake(self) -> None:
        """Ends the bake at the next timer step (or shot) and writes nothing."""
        self._job.cancel()

    # --- modal -----------------------------------------------------------------------------------

    def modal(self, context, event):
        if event.type == 'ESC':
            if event.value == 'PRESS':
                self._job.cancel()
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':
            # While frames are read the scene must hold still; the solve has its own copy of it.
            return {'PASS_THROUGH'} if self.solving else {'RUNNING_MODAL'}
        if not self.solving:
            return self._step_export(context)
        self._show_progress(context)
        if self._thread.is_alive():
            return {'PASS_THROUGH'}  # other timers' events are theirs too
        return self._finish(context)

    def _step_export(self, context):
        if self._job.cancelled:
            return self._end(context, {'WARNING'}, _CANCELLED)
        started = time.perf_counter()
        try:
            while time.perf_counter() - started < EXPORT_STEP_SECONDS:
                self._export_fraction = next(self._export)
        except StopIteration:
            self._thread = threading.Thread(target=self._solve, name="animrad solve", daemon=True)
            self._thread.start()
        except Exception as error:  # noqa: BLE001 - the bake ends with a message, never stays half-running
            return self._end(context, {'ERROR'}, _message(error))
        self._show_progress(context)
        return {'RUNNING_MODAL'}

    def _solve(self):
        try:
            self._job.solve()
        except Exception as error:  # handed to the main thread, which reports it
            self._error = error

    def _show_progress(self, context) -> None:
        fraction = self._job.progress.snapshot.fraction if self.solving else 0.0
        context.window_manager.progress_update(int(1000 * fraction))
        context.workspace.status_text_set("Animated Radiosity: %s (Esc to cancel)" % self.status_text())
        _redraw_panels(context)

    def _finish(self, context):
        if isinstance(self._error, bake_job.BakeCancelled):
            return self._end(context, {'WARNING'}, _CANCELLED)
        if self._error is not None:
            return self._end(context, {'ERROR'}, _message(self._error))
        try:
            self._job.write_back(context)  # this context: an undo during the solve replaces the scene's data
        except Exception as error:  # noqa: BLE001
            return self._end(context, {'ERROR'}, _message(error))
        return self._end(context, {'INFO'}, _summary(self._job.report), {'FINISHED'})

    def _end(self, context, level, message, outcome=frozenset({'CANCELLED'})):
        warnings = self._job.report.warnings
        self._release(context)
        _tell(self, level, message, warnings)
        return set(outcome)

    def cancel(self, context):
        """Blender ends the operator (a file is loaded, the window closes): stop the solve and free all."""
        self._job.cancel()
        if self._thread is not None:
            self._thread.join()  # the solve ends at its next shot
        self._release(context)

    def _release(self, context) -> None:
        global _running
        self._export.close()
        self._job.close()
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        context.workspace.status_text_set(None)
        _running = None
        _redraw_panels(context)


class RADIOSITY_OT_bake_control(bpy.types.Operator):
    """Stop the running bake and keep its result so far, or cancel it"""
    bl_idname = "radiosity.bake_control"
    bl_label = "Stop or Cancel the Bake"
    bl_options = {'INTERNAL'}

    action: bpy.props.EnumProperty(items=[
        ('STOP', "Stop", "Stop the bake and keep its result so far"),
        ('CANCEL', "Cancel", "Cancel the bake: nothing is changed")])

    @classmethod
    def description(cls, _context, properties):
        return next(item.description for item in cls.bl_rna.properties["action"].enum_items
                    if item.identifier == properties.action)

    @classmethod
    def poll(cls, _context):
        return _running is not None

    def execute(self, _context):
        if self.action == 'STOP':
            _running.stop()  # while the frames are read there is nothing to keep: no effect
        else:
            _running.cancel_bake()
        return {'FINISHED'}


class RADIOSITY_OT_remove_bake(bpy.types.Operator):
    """Remove the bake: radiosity attributes, display modifier, the baked light in the materials
    (their nodes as they were) and the materials the bake made"""
    bl_idname = "radiosity.remove_bake"
    bl_label = "Remove Bake"
    bl_options = {'REGISTER', 'UNDO'}

    selected_only: bpy.props.BoolProperty(
        name="Selected Only", default=True,
        description="Remove the bake from the selected objects only, not from every baked object")

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and writeback.file_has_bake()

    def execute(self, context):
        objects = context.selected_objects if self.selected_only else bpy.data.objects
        removed = writeback.remove_bake(objects)
        if removed == 0:
            self.report({'WARNING'}, "No selected object holds a bake")
            return {'CANCELLED'}
        if not writeback.file_has_bake():
            viewing.remove_material_override([layer for scene in bpy.data.scenes for layer in scene.view_layers])
            viewing.restore_solid()
        self.report({'INFO'}, "Removed the bake from %d objects" % removed)
        return {'FINISHED'}


classes = (RADIOSITY_OT_bake, RADIOSITY_OT_bake_control, RADIOSITY_OT_remove_bake)
