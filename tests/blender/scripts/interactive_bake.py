"""Drives the add-on's interactive bake in a Blender session with a window (run under Xvfb with
--enable-event-simulate): invoke() reads the frames from a modal timer, then solves on a worker
thread while events pass through. `blender -b` cannot exercise this path (there invoke() falls back
to execute() and timers never fire).

Arguments: finish|stop|cancel|reload RESULT.json
  finish  bakes the open file to completion (tolerance 0.05, 8 samples), then undoes and redoes it,
          removes the bake (Remove Bake, all objects) and undoes that;
  stop    bakes frames 1..3 with no error target (it runs until the script ends it) and, once the
          first shot is reported, moves the mouse into the 3D view, then orbits the view and steps the
          frame (simulated keys, sent again until they take effect), then presses Stop (keep the
          result so far);
  cancel  the same bake, starting on frame 2, and presses Esc (simulated) once the first shot is in;
  reload  the same bake, and loads the startup file once the first shot is in: Blender ends the
          operator, which must stop its solve and free everything.
Every step waits on what the bake reports, never on a fixed delay, so a slow or busy machine only
makes it take longer. Writes RESULT.json (the operator's outcome, what the user saw, the scene
before and after) and quits Blender; on an error, or if the bake never ends (WATCHDOG_SECONDS, far
beyond any bake here), it writes {"error": ...} instead, so the test never waits for a hang.
"""

import json
import os
import sys
import time
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

DISPLAY_MODIFIER = "Radiosity Display"
WINDOW_READY_SECONDS = 1.0   # let the first redraw happen before invoking
POLL_SECONDS = 0.2
WATCHDOG_SECONDS = 480.0     # below the test's hard timeout, so a hang still produces a result file
NO_TOLERANCE = 0.0           # the stop/cancel bakes run until the script ends them, however fast the machine
LONG_BAKE_SHOTS = 20000      # bounds those bakes should a key never arrive
KEY_RETRY_SECONDS = 3.0      # a key without effect after this is sent again
KEY_ATTEMPTS = 20
EVENTS_KEPT = 40             # the first events the operator passes through, for a failure's report


def observe_modal(operator_class, observed):
    """Wraps the operator's modal() to record what the test cannot see from outside: the timer events,
    the Esc (and whether the solve was still running then) and the result that ended the operator."""
    modal = operator_class.modal

    def recording_modal(self, context, event):
        if event.type == 'TIMER':
            observed["timer_events"] += 1
        elif len(observed["events"]) < EVENTS_KEPT:
            observed["events"].append([event.type, event.value, event.mouse_x, event.mouse_y])
        if event.type == 'ESC' and event.value == 'PRESS':
            observed["esc"] = {"shots": self._job.progress.snapshot.shots,
                               "solve_running": self.solving and self._thread.is_alive()}
        result = modal(self, context, event)
        if not result & {'RUNNING_MODAL', 'PASS_THROUGH'}:
            observed["outcome"] = sorted(result)
            observed["shots"] = self._job.progress.snapshot.shots
            observed["stopped"] = self._job.report.stopped
        return result

    operator_class.modal = recording_modal


def main_window_region(area_type='VIEW_3D'):
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == area_type)
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def scene_state():
    """Everything a bake may change (names and settings; the values are checked separately)."""
    scene, view_layer = bpy.context.scene, bpy.context.view_layer
    objects = {}
    for obj in scene.objects:
        entry = {"modifiers": [[modifier.name, modifier.show_viewport, getattr(modifier, "levels", None)]
                               for modifier in obj.modifiers]}
        if obj.type == 'MESH':
            mesh = obj.data
            entry["attributes"] = sorted(attribute.name for attribute in mesh.attributes)
            active = mesh.color_attributes.active_color
            entry["active_color"] = active.name if active else None
        objects[obj.name] = entry
    shadings = {screen.name: [[space.shading.type, space.shading.light, space.shading.color_type]
                              for area in screen.areas for space in area.spaces if space.type == 'VIEW_3D']
                for screen in bpy.data.screens}
    return {
        "frame": [scene.frame_current, scene.frame_subframe],
        "view_transform": scene.view_settings.view_transform,
        "material_override": view_layer.material_override.name if view_layer.material_override else None,
        "node_groups": sorted(group.name for group in bpy.data.node_groups),
        "materials": sorted(material.name for material in bpy.data.materials),
        "data_objects": sorted(obj.name for obj in bpy.data.objects),  # carriers are in no scene
        "meshes": sorted(mesh.name for mesh in bpy.data.meshes),
        "viewport_shading": shadings,
        "screen": bpy.context.window_manager.windows[0].screen.name,
        "objects": objects,
    }


def baked_values():
    """Per mesh object: its radiosity_* attributes and the summary of radiosity_0001, if present."""
    values = {}
    for obj in bpy.context.scene.objects:
        if obj.type != 'MESH':
            continue
        attribute = obj.data.attributes.get("radiosity_0001")
        values[obj.name] = {
            "radiosity_attributes": util.radiosity_attributes(obj.data),
            "radiosity_0001": util.summary(util.rgb_values(attribute)) if attribute is not None else None,
            "display_modifier": obj.modifiers.get(DISPLAY_MODIFIER) is not None,
        }
    return values


def view_rotation(area):
    return list(area.spaces.active.region_3d.view_rotation)


class Session:
    def __init__(self, mode, result_path):
        self.mode = mode
        self.result_path = result_path
        self.observed = {"timer_events": 0, "events": [], "esc": None, "outcome": None, "shots": None, "stopped": None}
        self.result = {"mode": mode, "background": bpy.app.background}
        self.addon = None
        self.acted = False  # act() runs once, after the first shot
        self.keys_sent_at = None
        self.done = False

    def step(self, action):
        """Runs one timer step; any exception ends the session with an error result."""
        if self.done:
            return None
        try:
            return action()
        except Exception:  # noqa: BLE001 - reported to the test, which fails on it
            self.finish(error=traceback.format_exc())
            return None

    def start(self):
        self.addon = util.load_addon(lambda module: observe_modal(module.operators.RADIOSITY_OT_bake, self.observed))
        scene = bpy.context.scene
        scene.animrad.compact_storage = False  # the test reads radiosity_NNNN: every frame as it is
        if self.mode == "finish":
            scene.animrad.tolerance, scene.animrad.samples = 0.05, 8  # blender_run.DRAFT: fast
        else:
            scene.frame_start, scene.frame_end, scene.frame_current = 1, 3, 2
            scene.animrad.tolerance = NO_TOLERANCE
            scene.animrad.max_shots = LONG_BAKE_SHOTS
        self.result["before"] = scene_state()
        window, area, region = main_window_region()
        with bpy.context.temp_override(window=window, area=area, region=region):
            self.result["invoke"] = sorted(bpy.ops.radiosity.bake('INVOKE_DEFAULT'))
        # persistent: the reload mode loads another file, which drops other timers
        bpy.app.timers.register(lambda: self.step(self.poll), first_interval=POLL_SECONDS, persistent=True)

    def first_shot_in(self):
        bake = self.addon.operators.running_bake()
        return bake is not None and bake.solving and bake._job.progress.snapshot.shots >= 1

    def act(self):
        """Once the solve has shot: cancel with Esc, or work in the viewport and then Stop."""
        window, area, region = main_window_region()
        if self.mode == "reload":
            bake = self.addon.operators.running_bake()
            thread, job = bake._thread, bake._job  # the operator itself is gone after the load
            bpy.ops.wm.read_homefile()
            self.result["reloaded"] = {"running_bake": self.addon.operators.running_bake() is not None,
                                       "solve_alive": thread.is_alive(), "native_scene_freed": job._native is None}
            bpy.app.timers.register(lambda: self.step(self.finish), first_interval=POLL_SECONDS, persistent=True)
            return
        if self.mode == "cancel":
            window.event_simulate(type='ESC', value='PRESS')
            window.event_simulate(type='ESC', value='RELEASE')
            return
        self.result["during"] = {"rotation_before": view_rotation(area), "frame_before": bpy.context.scene.frame_current,
                                 "window": [window.width, window.height],
                                 "area": [area.x, area.y, area.width, area.height],
                                 "region": [region.x, region.y, region.width, region.height],
                                 "key_attempts": 0, "attempts": []}
        # The mouse enters the view first, on its own step, as a user's would before pressing a key there.
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=self.view_centre()[0], y=self.view_centre()[1])
        self.keys_sent_at = None

    @staticmethod
    def view_centre():
        _window, _area, region = main_window_region()
        return region.x + region.width // 2, region.y + region.height // 2

    def send_keys(self, keys):
        window = main_window_region()[0]
        x, y = self.view_centre()
        for key in keys:
            window.event_simulate(type=key, value='PRESS', x=x, y=y)
            window.event_simulate(type=key, value='RELEASE', x=x, y=y)
        self.result["during"]["key_attempts"] += 1
        self.keys_sent_at = time.monotonic()

    def worked_during_the_bake(self):
        """After the simulated keys were handled: record what the user saw, then press Stop.
        A key without effect after KEY_RETRY_SECONDS is sent again (counted in key_attempts)."""
        _window, area, _region = main_window_region()
        during = self.result["during"]
        rotated = view_rotation(area) != during["rotation_before"]
        stepped = bpy.context.scene.frame_current != during["frame_before"]
        if self.keys_sent_at is None:
            self.send_keys(('NUMPAD_4', 'RIGHT_ARROW'))  # orbit the view; next frame
            return False
        if not (rotated and stepped):
            if time.monotonic() - self.keys_sent_at > KEY_RETRY_SECONDS:
                during["attempts"].append({"rotated": rotated, "stepped": stepped})
                if during["key_attempts"] >= KEY_ATTEMPTS:
                    raise RuntimeError("the simulated keys had no effect in %d attempts (%r; events the bake "
                                       "passed on: %r)" % (KEY_ATTEMPTS, during, self.observed["events"]))
                self.send_keys([key for key, done in (('NUMPAD_4', rotated), ('RIGHT_ARROW', stepped)) if not done])
            return False
        bake = self.addon.operators.running_bake()
        during.update(rotated=rotated, frame_after=bpy.context.scene.frame_current,
                      solve_running=bake is not None and bake._thread.is_alive())
        self.result["stop"] = sorted(bpy.ops.radiosity.bake_control(action='STOP'))
        return True

    def poll(self):
        if self.observed["outcome"] is None:
            if self.mode != "finish" and not self.acted and self.first_shot_in():
                self.act()
                self.acted = True
            elif self.mode == "stop" and self.acted and "stop" not in self.result:
                self.worked_during_the_bake()
            return POLL_SECONDS
        if self.mode == "stop" and "stop" not in self.result:
            during = self.result.get("during")
            self.finish(error="the bake ended (%r) before the simulated keys reached the viewport and the timeline "
                              "(%r)" % (self.observed, during))
            return None
        self.result["after"] = scene_state()
        self.result["values"] = baked_values()
        self.result["registered_operators"] = [op.bl_idname for op in bpy.context.window_manager.operators]
        self.result["last_outcome"] = list(self.addon.operators.last_outcome())
        if self.mode == "finish":
            window, area, region = main_window_region()
            steps = {"undo": bpy.ops.ed.undo, "redo": bpy.ops.ed.redo,
                     # undo=True: an operator called from Python pushes an undo step only when asked
                     "remove": lambda: bpy.ops.radiosity.remove_bake('EXEC_DEFAULT', True, selected_only=False),
                     "remove_undo": bpy.ops.ed.undo}
            for step, operator in steps.items():
                with bpy.context.temp_override(window=window, area=area, region=region):
                    operator()
                self.result["after_" + step] = scene_state()
        self.finish()
        return None

    def finish(self, error=None):
        self.done = True
        self.result["observed"] = self.observed
        if error is not None:
            self.result["error"] = error
        with open(self.result_path, "w", encoding="utf-8") as result_file:
            json.dump(self.result, result_file)
        util.quit_blender()


def main():
    mode, result_path = util.arguments()
    session = Session(mode, result_path)
    bpy.app.timers.register(lambda: session.step(session.start), first_interval=WINDOW_READY_SECONDS)
    bpy.app.timers.register(lambda: session.step(lambda: session.finish(
        error="no result after %g s (observed so far: %r)" % (WATCHDOG_SECONDS, session.observed))),
        first_interval=WATCHDOG_SECONDS, persistent=True)


main()
