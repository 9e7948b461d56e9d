"""The bake operator. In the UI the solve runs on a worker thread while a modal timer shows
progress; Esc cancels and leaves the scene untouched (results are written only after success)."""
import threading

import bpy

from . import bake_job, viewing, writeback
from .scene_data import BakeError


def _report_warnings(operator, report) -> None:
    for message in report.warnings:
        operator.report({'WARNING'}, message)


def _summary(report) -> str:
    return ("Baked %d frames: %d shots, residual %.2e (export %.1f s, solve %.1f s, write %.1f s)"
            % (report.frames, report.shots, report.residual, report.export_seconds, report.solve_seconds,
               report.write_seconds))


class RADIOSITY_OT_bake(bpy.types.Operator):
    """Bake diffuse radiosity for every frame of the range into color attributes"""
    bl_idname = "radiosity.bake"
    bl_label = "Bake Animated Radiosity"
    bl_options = {'REGISTER', 'UNDO'}

    _job = None
    _thread = None
    _timer = None
    _error = None

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT'

    def execute(self, context):
        try:
            report = bake_job.run_bake(context)
        except BakeError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        _report_warnings(self, report)
        self.report({'INFO'}, _summary(report))
        return {'FINISHED'}

    def invoke(self, context, _event):
        if bpy.app.background:
            return self.execute(context)
        self._job = bake_job.BakeJob(context, bake_job.settings_from_scene(context.scene))
        try:
            self._job.export()
        except BakeError as error:
            self._job.close()
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._thread = threading.Thread(target=self._solve, name="animrad solve", daemon=True)
        self._thread.start()
        window_manager = context.window_manager
        window_manager.progress_begin(0, 1000)
        self._timer = window_manager.event_timer_add(0.2, window=context.window)
        window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _solve(self):
        try:
            self._job.solve()
        except Exception as error:  # handed to the main thread, which reports it
            self._error = error

    def modal(self, context, event):
        if event.type == 'ESC':
            self._job.cancel()
        if event.type != 'TIMER':
            return {'RUNNING_MODAL'}  # the scene must not change under the bake
        progress = self._job.progress
        context.window_manager.progress_update(int(1000 * progress.snapshot.fraction))
        context.workspace.status_text_set("Animated Radiosity: %s (Esc to cancel)" % progress.status_text())
        if self._thread.is_alive():
            return {'RUNNING_MODAL'}
        return self._finish(context)

    def _finish(self, context):
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        context.workspace.status_text_set(None)
        try:
            if isinstance(self._error, bake_job.BakeCancelled):
                self.report({'WARNING'}, "Bake cancelled; nothing was changed")
                return {'CANCELLED'}
            if self._error is not None:
                raise self._error
            self._job.write_back()
        except BakeError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            self._job.close()
        _report_warnings(self, self._job.report)
        self.report({'INFO'}, _summary(self._job.report))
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
        return context.mode == 'OBJECT' and any(writeback.is_baked(obj) for obj in bpy.data.objects)

    def execute(self, context):
        objects = context.selected_objects if self.selected_only else bpy.data.objects
        removed = writeback.remove_bake(objects)
        if removed == 0:
            self.report({'WARNING'}, "No selected object holds a bake")
            return {'CANCELLED'}
        if not any(writeback.is_baked(obj) for obj in bpy.data.objects):
            viewing.remove_material_override([layer for scene in bpy.data.scenes for layer in scene.view_layers])
            viewing.restore_solid()
        self.report({'INFO'}, "Removed the bake from %d objects" % removed)
        return {'FINISHED'}


classes = (RADIOSITY_OT_bake, RADIOSITY_OT_remove_bake)
