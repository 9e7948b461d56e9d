"""Export -> solve -> write-back, usable from the operator and from the headless entry (touches bpy).

The three phases are separate so the operator can run solve() on a worker thread: export() and
write_back() must run on Blender's main thread, solve() touches only the native scene.
"""
import threading
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Generator, List, Optional

import bpy
import numpy as np

from . import export, native, preferences, progress, results_file, viewing, writeback
from .display_names import (BACK_DISPLAY_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE, DISPLAY_ATTRIBUTE, LAST_FRAME,
                            LIGHT_ATTRIBUTE)
from .scene_data import BakeError, SceneData

# What solve() raises when cancel() ended it, named here so callers need not import the binding.
BakeCancelled = native.RadiosityCancelled


@dataclass
class BakeSettings:
    """One bake's settings. Those the user sets have no defaults here: they come from the scene
    (settings_from_scene), whose defaults are properties.py's."""
    frame_start: int
    frame_end: int
    tolerance: float
    max_shots: int
    samples: int
    mode: str
    threads: int
    ambient: bool
    setup_viewing: bool      # Solid mode shows the bake (the current screen's viewports, Workbench)
    material_override: bool  # the view layer renders the bake alone
    storage_bound: float     # 0: every frame's light as it is; else compact storage within this bound
    export_scene_path: Optional[str] = None  # also write the library's scene file
    export_only: bool = False                # stop after writing it
    import_results_path: Optional[str] = None  # the results of a solve done elsewhere, instead of solving


def frame_range_problem(start: int, end: int) -> Optional[str]:
    """What makes frames start..end unbakeable, or None (also the headless entry's check of --frames)."""
    if end < start:
        return "the frame range %d..%d is empty" % (start, end)
    if start < 0 or end > LAST_FRAME:
        return ("the frame range must lie within 0..%d (attribute names have four digits), not %d..%d"
                % (LAST_FRAME, start, end))
    return None


def _machine_threads() -> int:
    """The add-on preferences' threads (0: all cores); a thread count belongs to the machine, not the file."""
    machine = preferences.current()
    return machine.threads if machine is not None else 0


def settings_from_scene(scene, **overrides) -> BakeSettings:
    """The scene's add-on settings (scene.animrad), with keyword overrides (None values ignored)."""
    props = scene.animrad
    start, end = (scene.frame_start, scene.frame_end) if props.use_scene_range else (props.frame_start, props.frame_end)
    settings = BakeSettings(frame_start=start, frame_end=end, tolerance=props.tolerance, max_shots=props.max_shots,
                            samples=props.samples, mode=props.mode, threads=_machine_threads(), ambient=props.ambient,
                            setup_viewing=props.setup_viewing, material_override=props.material_override,
                            storage_bound=props.storage_error / 100 if props.compact_storage else 0.0)
    for key, value in overrides.items():
        if value is not None:
            if not hasattr(settings, key):
                raise TypeError("unknown bake setting %r" % key)
            setattr(settings, key, value)
    return settings


@dataclass
class BakeReport:
    frames: int = 0
    shots: int = 0
    light_shots: int = 0
    rays: int = 0
    residual: float = 0.0
    stopped: bool = False  # stop() ended the solve before its tolerance or shot limit
    receivers: int = 0
    faces: int = 0
    threads: int = 0
    export_seconds: float = 0.0
    solve_seconds: float = 0.0
    write_seconds: float = 0.0
    history: List[List[float]] = field(default_factory=list)   # [shot, seconds, relative residual]
    warnings: List[str] = field(default_factory=list)
    stopped: bool = False  # stop() ended the solve before the tolerance or max_shots: the results so far
    objects: dict = field(default_factory=dict)  # name -> {"dynamic", "static_in_library", ...}

    def to_dict(self) -> dict:
        return asdict(self)


class BakeJob:
    def __init__(self, context, settings: BakeSettings,
                 on_progress: Optional[Callable[[progress.Progress], None]] = None):
        """on_progress(self.progress), when given, runs after every shot on the thread that runs solve()."""
        self.context = context
        self.settings = settings
        self.report = BakeReport()
        self.progress = progress.Progress(settings.tolerance)  # updated by the solve thread
        self._progress_listener = on_progress
        self._cancel = threading.Event()
        self._stop = threading.Event()
        self._native: Optional[native.Scene] = None
        self._scene_data: Optional[SceneData] = None
        self._mesh_indices: List[int] = []
        self._imported = None  # (radiance, incoming) per mesh from a results file, instead of a solve

    @property
    def frames(self) -> List[int]:
        return list(range(self.settings.frame_start, self.settings.frame_end + 1))

    def export(self) -> None:
        for _fraction in self.export_steps():
            pass

    def export_steps(self) -> Generator[float, None, None]:
        """export() a frame at a time, for the modal bake: yields the fraction of frames read. Closing
        it early restores the current frame and leaves no native scene."""
        problem = frame_range_problem(self.settings.frame_start, self.settings.frame_end)
        if problem is not None:
            raise BakeError(problem)
        frames = self.frames
        steps = export.gather(self.context, frames, check_memory=self._check_memory)
        busy = 0.0  # the time spent reading, not the time the modal bake waits between steps
        try:
            while True:
                started = time.perf_counter()
                try:
                    read = next(steps)
                except StopIteration as finished:
                    data = finished.value
                    break
                finally:
                    busy += time.perf_counter() - started
                yield read / len(frames)
        finally:
            steps.close()  # restores the current frame when the caller stops early
        started = time.perf_counter()
        scene = native.Scene(len(data.frames))
        self._native = scene
        self._mesh_indices = [scene.add_mesh(m.name, m.triangle_vertices, m.triangle_corners, m.triangle_faces,
                                             m.positions, m.corner_normals, m.reflectance, m.emission, m.presence,
                                             m.casts_shadows, m.shadowed)
                              for m in data.meshes]
        for light in data.lights:
            scene.add_light(light.name, light.type, light.position, light.direction, light.intensity,
                            light.spot_angle, light.spot_blend, light.spot_falloff, light.casts_shadows)
        for distant in data.distant_sets:
            scene.add_distant_set(distant.name, distant.directions, distant.intensity)
        if self.settings.export_scene_path:
            scene.write_file(self.settings.export_scene_path)
        self._scene_data = data
        self.report.warnings = list(data.warnings) + scene.warnings()
        self.report.frames = len(data.frames)
        self._describe_meshes()
        self.report.export_seconds = busy + time.perf_counter() - started

    def _memory_needed(self, counts: List[dict], light_count: int):
        s = self.settings
        frames = len(self.frames)
        solve, within_limits = native.estimate_memory(frames, counts, light_count, samples=s.samples,
                                                      threads=s.threads)
        if s.import_results_path:  # solved elsewhere: only the export and the write-back are here
            solve = 0
        return solve + sum(export.held_bytes(c, frames) for c in counts), within_limits

    def _check_memory(self, objects: dict, light_count: int) -> None:
        """Refuses, before the export reads a single frame, a bake that would not fit in memory."""
        needed, within_limits = self._memory_needed(list(objects.values()), light_count)
        budget = native.memory_budget()
        if within_limits and needed <= budget:
            return
        largest, largest_needs = max(((name, self._memory_needed([c], 0)[0]) for name, c in objects.items()),
                                     key=lambda item: item[1])
        frames = len(self.frames)
        if not within_limits:
            raise BakeError("the scene is too large for the solver over %d frames (2^32 or more faces, triangles or "
                            "face corners in all, or a size beyond 64 bits); object '%s' is the largest"
                            % (frames, largest))
        raise BakeError("baking %d frames needs about %.1f GB of memory (estimate: %d bytes), more than the %.1f GB "
                        "budget (this machine's memory or the process's limit); object '%s' needs the most "
                        "(%.1f GB): bake fewer frames, or simplify or hide that object"
                        % (frames, needed / 1e9, needed, budget / 1e9, largest, largest_needs / 1e9))

    def _describe_meshes(self) -> None:
        for mesh, index in zip(self._scene_data.meshes, self._mesh_indices):
            info = self._native.mesh_info(index)
            if mesh.back_of is not None:  # the back of an open surface: part of its object's entry
                self.report.objects[mesh.back_of].update(two_sided=True, back_receivers=info["receiver_count"])
                continue
            self.report.objects[mesh.name] = {
                "dynamic": mesh.is_dynamic, "static_in_library": bool(info["is_static"]),
                "faces": mesh.face_count, "corners": mesh.corner_count, "receivers": info["receiver_count"],
                "has_presence": mesh.presence is not None, "attributes": mesh.write_back, "two_sided": False}

    def cancel(self) -> None:
        """Ends the solve at the next shot, discarding it: solve() raises BakeCancelled."""
        self._cancel.set()

    def stop(self) -> None:
        """Ends the solve at the next shot, keeping the results so far: solve() returns, with
        report.stopped set, and write_back() writes them."""
        self._stop.set()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    def _on_progress(self, fraction: float, shots: int, residual: float) -> bool:
        self.progress.update(fraction, shots, residual)
        if self._progress_listener is not None:
            self._progress_listener(self.progress)
        return self._cancel.is_set() or self._stop.is_set()

    def solve(self) -> None:
        """Raises BakeCancelled when cancelled; after stop() (and no cancel()) returns as after a full solve."""
        s = self.settings
        started = time.perf_counter()
        try:
            self._native.solve(mode=s.mode, tolerance=s.tolerance, max_shots=s.max_shots, samples=s.samples,
                               threads=s.threads, ambient=s.ambient, progress=self._on_progress)
        except BakeCancelled:
            if self._cancel.is_set() or not self._stop.is_set():
                raise
            self.report.stopped = True  # the library keeps the partial results readable
        finally:
            self.report.solve_seconds = time.perf_counter() - started
        stats = self._native.stats()
        for key in ("shots", "light_shots", "rays", "residual", "receivers", "faces", "threads"):
            setattr(self.report, key, stats[key])
        self.report.history = self._native.history().tolist()
        self._describe_meshes()  # receivers are known once the solve has built them

    def import_results(self) -> None:
        """Takes the results of a solve done elsewhere (settings.import_results_path, what `animrad
        SCENE --results` wrote for the scene file the export wrote with --export-scene) instead of
        solving: after export(), before write_back(). BakeError when the file is not a results file
        or was solved for another scene or frames."""
        path = self.settings.import_results_path
        try:
            frames, radiance, incoming = results_file.read(path)
        except (OSError, results_file.ResultsFileError) as error:
            raise BakeError("cannot import results: %s" % error) from None
        corners = [mesh.corner_count for mesh in self._scene_data.meshes]
        found = [int(r.shape[1]) for r in radiance]
        if frames != len(self._scene_data.frames) or found != corners:
            raise BakeError("%s holds results for %d frames of %d meshes with %d corners; this scene exports %d "
                            "frames of %d meshes with %d corners: solve the scene file that --export-scene writes for "
                            "the same frames, and import it into the file it was exported from"
                            % (path, frames, len(found), sum(found), len(self._scene_data.frames), len(corners),
                               sum(corners)))
        self._imported = (radiance, incoming)

    def _corner_values(self, index: int, incoming: bool) -> np.ndarray:
        """(frames, corners, 3) radiance or incoming light of mesh index, solved here or imported."""
        if self._imported is not None:  # float32 views of the file: the write-back copies them once
            return self._imported[1 if incoming else 0][index]
        read = self._native.corner_incoming if incoming else self._native.corner_radiance
        return np.stack([read(index, f) for f in range(len(self._scene_data.frames))])

    def write_back(self, context=None) -> None:
        """context: the caller's current one (default: the one the job started with)."""
        context = context or self.context
        started = time.perf_counter()
        frames = self._scene_data.frames
        results = {}  # object name -> display layer -> (frames, corners, 3)
        surfaces = {mesh.name: mesh.evaluated_surface for mesh in self._scene_data.meshes
                    if mesh.evaluated_surface is not None}
        textured = set()
        for mesh, index in zip(self._scene_data.meshes, self._mesh_indices):
            if not (mesh.write_back or mesh.back_of is not None):
                continue
            back = mesh.back_of is not None
            layers = results.setdefault(mesh.back_of if back else mesh.name, {})
            layers[BACK_DISPLAY_ATTRIBUTE if back else DISPLAY_ATTRIBUTE] = self._corner_values(index, False)
            if mesh.textured_materials:
                layers[BACK_LIGHT_ATTRIBUTE if back else LIGHT_ATTRIBUTE] = self._corner_values(index, True)
                textured.update(mesh.textured_materials)
        self.report.warnings += writeback.write_results(context.scene, frames, results, surfaces, textured,
                                                        self.settings.storage_bound)
        if self.settings.setup_viewing:
            viewing.show_in_solid(context.scene, context.screen)
        if self.settings.material_override:
            viewing.use_material_override(context.view_layer)
        self.report.write_seconds = time.perf_counter() - started

    def close(self) -> None:
        if self._native is not None:
            self._native.close()
            self._native = None


def run_bake(context=None, on_progress=None, **overrides) -> BakeReport:
    """Bakes synchronously with the scene's settings and overrides (see BakeSettings); on_progress
    as for BakeJob, here on the calling thread."""
    context = context or bpy.context
    job = BakeJob(context, settings_from_scene(context.scene, **overrides), on_progress)
    try:
        job.export()
        if not job.settings.export_only:
            job.solve()
            job.write_back()
    finally:
        job.close()
    return job.report
