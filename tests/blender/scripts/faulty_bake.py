"""Fails a bake on purpose through the add-on's fault hook (writeback.after_attribute_written).

    writeback [BOUND]  bakes the open file (BakeJob: export, solve, write_back) with the hook raising
                       once half of the attributes are written; prints snapshots taken before and
                       after, then bakes again without the hook (the rollback left a bakeable file);
                       with BOUND, in compact storage within it (its carriers are made per object,
                       before the object's attributes)
    bake_py ARGS...    runs bake.py's main(ARGS) with the hook raising at the third attribute
"""

import importlib.util
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


class InjectedFault(RuntimeError):
    pass


def failing_after(count, written):
    def hook(mesh_name, attribute_name):
        written.append((mesh_name, attribute_name))
        if len(written) == count:
            raise InjectedFault("injected fault after %d attributes" % count)
    return hook


def fail_write_back(bound):
    addon = util.load_addon()
    before = util.snapshot()
    job = addon.bake_job.BakeJob(bpy.context, addon.bake_job.settings_from_scene(
        bpy.context.scene, tolerance=0.05, samples=8, storage_bound=bound))
    written, raised = [], None
    try:
        job.export()
        job.solve()
        baked_meshes = sum(1 for info in job.report.objects.values() if info["attributes"])
        # radiosity_NNNN per frame and radiosity; in compact storage radiosity_element and radiosity
        total = baked_meshes * (2 if bound else len(job.frames) + 1)
        addon.writeback.after_attribute_written = failing_after(total // 2, written)
        job.write_back()
    except InjectedFault as error:
        raised = str(error)
    finally:
        addon.writeback.after_attribute_written = None
        job.close()
    after = util.snapshot()
    report = addon.bake_job.run_bake(bpy.context, tolerance=0.05, samples=8)
    util.emit({"raised": raised, "written": len(written), "total": total, "before": before, "after": after,
               "rebaked_frames": report.frames})


def fail_bake_py(argv):
    repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    spec = importlib.util.spec_from_file_location("bake", os.path.join(repository, "bake.py"))
    bake = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bake)
    load_addon = bake.load_addon

    def load_failing_addon(before_register=None):
        module = load_addon(before_register)
        module.writeback.after_attribute_written = failing_after(3, [])
        return module
    bake.load_addon = load_failing_addon
    bake.main(argv)


arguments = util.arguments()
if arguments[0] == "writeback":
    fail_write_back(float(arguments[1]) if len(arguments) > 1 else 0.0)
elif arguments[0] == "bake_py":
    fail_bake_py(arguments[1:])
else:
    raise SystemExit("unknown mode %r" % arguments[0])
