"""Cancels a bake after its first shot the way the add-on's operator does (BakeJob: export, Esc ->
cancel(), the solve raises BakeCancelled, nothing is written back) and prints a snapshot of
everything a bake may touch, taken before and after. Arguments: none (bakes the open file)."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


addon = util.load_addon()
before = util.snapshot()
job = addon.bake_job.BakeJob(bpy.context, addon.bake_job.settings_from_scene(bpy.context.scene))
cancelled = False
try:
    job.export()
    job.cancel()  # Esc before the first progress report: the solve stops after one shot
    job.solve()
except addon.bake_job.BakeCancelled:
    cancelled = True
finally:
    job.close()
util.emit({"cancelled": cancelled, "shots": job.progress.snapshot.shots, "before": before, "after": util.snapshot()})
