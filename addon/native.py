"""ctypes binding of libanimrad (csrc/include/animrad.h). The only module that imports ctypes.

Takes and returns plain C-contiguous numpy arrays; every failure raises RadiosityError carrying
animrad_scene_last_error().
"""
import ctypes
import os
from typing import Callable, List, Optional

import numpy as np

from .scene_data import BakeError

_ADDON_DIR = os.path.dirname(os.path.abspath(__file__))
_LIBRARY_NAME = "libanimrad.so"
# The package carries its own Embree (cmake/animrad_bundle.cmake), which may be another major
# version than the one Blender links (Debian's Blender 4.3 links Embree 4, whose functions have the
# same names as Embree 3's): deep binding makes the library and what it carries find their own
# symbols before those Blender has loaded.
_LOAD_MODE = ctypes.RTLD_LOCAL | getattr(os, "RTLD_DEEPBIND", 0)

# The library version these mirrors follow (major, minor): before 1.0 every minor may change the ABI.
EXPECTED_VERSION = (0, 5)

OK = 0
ERROR_LIMIT = 3
ERROR_CANCELLED = 6

MODES = {'SIMULTANEOUS': 0, 'PER_FRAME': 1}
LIGHT_TYPES = {'POINT': 0, 'SPOT': 1, 'SUN': 2, 'DISTANT_SET': 3}
SPOT_FALLOFFS = {'NONE': 0, 'COSINE': 1}

_u8p = ctypes.POINTER(ctypes.c_uint8)
_u32p = ctypes.POINTER(ctypes.c_uint32)
_u64p = ctypes.POINTER(ctypes.c_uint64)
_floatp = ctypes.POINTER(ctypes.c_float)


class RadiosityError(BakeError):
    """An error reported by libanimrad (or the library could not be loaded)."""

    def __init__(self, message: str, code: int = -1):
        super().__init__(message)
        self.code = code


class RadiosityCancelled(RadiosityError):
    """The progress callback asked the solve to stop."""


class _MeshDesc(ctypes.Structure):
    _fields_ = [
        ("name", ctypes.c_char_p),
        ("vertex_count", ctypes.c_uint32),
        ("triangle_count", ctypes.c_uint32),
        ("corner_count", ctypes.c_uint32),
        ("face_count", ctypes.c_uint32),
        ("triangle_vertices", _u32p),
        ("triangle_corners", _u32p),
        ("triangle_faces", _u32p),
        ("positions", _floatp),
        ("corner_normals", _floatp),
        ("positions_per_frame", ctypes.c_uint8),
        ("reflectance", _floatp),
        ("reflectance_per_frame", ctypes.c_uint8),
        ("emission", _floatp),
        ("emission_per_frame", ctypes.c_uint8),
        ("presence", _u8p),
        ("casts_no_shadows", ctypes.c_uint8),
        ("shoots_unshadowed", ctypes.c_uint8),
    ]


class _MeshInfo(ctypes.Structure):
    _fields_ = [
        ("is_static", ctypes.c_uint8),
        ("receiver_count", ctypes.c_uint32),
        ("degenerate_triangles", ctypes.c_uint32),
        ("clamped_reflectances", ctypes.c_uint32),
    ]


class _LightDesc(ctypes.Structure):
    _fields_ = [
        ("name", ctypes.c_char_p),
        ("type", ctypes.c_int),
        ("position", _floatp),
        ("direction", _floatp),
        ("transform_per_frame", ctypes.c_uint8),
        ("intensity", _floatp),
        ("intensity_per_frame", ctypes.c_uint8),
        ("spot_angle", ctypes.c_float),
        ("spot_blend", ctypes.c_float),
        ("spot_falloff", ctypes.c_int),
        ("direction_count", ctypes.c_uint32),
        ("casts_no_shadows", ctypes.c_uint8),
    ]


class _MeshCounts(ctypes.Structure):
    _fields_ = [
        ("vertex_count", ctypes.c_uint32),
        ("triangle_count", ctypes.c_uint32),
        ("corner_count", ctypes.c_uint32),
        ("face_count", ctypes.c_uint32),
        ("largest_face_triangles", ctypes.c_uint32),
        ("positions_per_frame", ctypes.c_uint8),
        ("reflectance_per_frame", ctypes.c_uint8),
        ("has_emission", ctypes.c_uint8),
        ("emission_per_frame", ctypes.c_uint8),
        ("has_presence", ctypes.c_uint8),
    ]


_PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_uint64,
                                ctypes.c_double)


class _Options(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("mode", ctypes.c_int),
        ("max_shots", ctypes.c_uint64),
        ("tolerance", ctypes.c_double),
        ("samples", ctypes.c_uint32),
        ("threads", ctypes.c_uint32),
        ("seed", ctypes.c_uint32),
        ("patch_faces", ctypes.c_uint32),
        ("ambient", ctypes.c_uint8),
        ("progress", _PROGRESS_FN),
        ("progress_user_data", ctypes.c_void_p),
    ]


class _Stats(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("shots", ctypes.c_uint64),
        ("light_shots", ctypes.c_uint64),
        ("rays", ctypes.c_uint64),
        ("dynamic_rays", ctypes.c_uint64),
        ("form_factors", ctypes.c_uint64),
        ("residual", ctypes.c_double),
        ("seconds_build", ctypes.c_double),
        ("seconds_bvh", ctypes.c_double),
        ("seconds_visibility", ctypes.c_double),
        ("seconds_form_factors", ctypes.c_double),
        ("seconds_bookkeeping", ctypes.c_double),
        ("seconds_total", ctypes.c_double),
        ("frames", ctypes.c_uint32),
        ("receivers", ctypes.c_uint32),
        ("faces", ctypes.c_uint32),
        ("threads", ctypes.c_uint32),
        ("cancelled", ctypes.c_uint8),
    ]


class _ShotRecord(ctypes.Structure):
    _fields_ = [
        ("shooter", ctypes.c_uint64),
        ("frame", ctypes.c_uint32),
        ("seconds", ctypes.c_double),
        ("residual", ctypes.c_double),
        ("relative", ctypes.c_double),
    ]


class _Limits(ctypes.Structure):
    _fields_ = ([(name, ctypes.c_uint32) for name in ("struct_size", "max_frames", "max_threads", "max_patch_faces",
                                                      "max_samples", "default_samples", "default_patch_faces")]
                + [("default_tolerance", ctypes.c_double)]
                + [(name, ctypes.c_float) for name in ("max_reflectance", "max_coordinate", "max_radiance")])


# Every mirror with its animrad_struct value (animrad_struct_size), checked when the library loads.
STRUCTS = {
    "animrad_mesh_desc": (_MeshDesc, 0),
    "animrad_mesh_info": (_MeshInfo, 1),
    "animrad_light_desc": (_LightDesc, 2),
    "animrad_mesh_counts": (_MeshCounts, 3),
    "animrad_options": (_Options, 4),
    "animrad_stats": (_Stats, 5),
    "animrad_shot_record": (_ShotRecord, 6),
    "animrad_limits": (_Limits, 7),
}


def _sized(structure, **fields):
    """A mirror struct with these fields and struct_size set, as the library requires."""
    return structure(struct_size=ctypes.sizeof(structure), **fields)


_scene_p = ctypes.c_void_p
_SIGNATURES = {
    "animrad_result_string": (ctypes.c_char_p, [ctypes.c_int]),
    "animrad_version": (ctypes.c_uint32, []),
    "animrad_struct_size": (ctypes.c_size_t, [ctypes.c_int]),
    "animrad_get_limits": (ctypes.c_int, [ctypes.POINTER(_Limits)]),
    "animrad_scene_create": (ctypes.c_int, [ctypes.c_uint32, ctypes.POINTER(_scene_p)]),
    "animrad_scene_destroy": (None, [_scene_p]),
    "animrad_scene_last_error": (ctypes.c_char_p, [_scene_p]),
    "animrad_scene_warning_count": (ctypes.c_uint32, [_scene_p]),
    "animrad_scene_warning": (ctypes.c_char_p, [_scene_p, ctypes.c_uint32]),
    "animrad_scene_add_mesh": (ctypes.c_int, [_scene_p, ctypes.POINTER(_MeshDesc), _u32p]),
    "animrad_scene_get_mesh_info": (ctypes.c_int, [_scene_p, ctypes.c_uint32, ctypes.POINTER(_MeshInfo)]),
    "animrad_scene_add_light": (ctypes.c_int, [_scene_p, ctypes.POINTER(_LightDesc), _u32p]),
    "animrad_solve": (ctypes.c_int, [_scene_p, ctypes.POINTER(_Options)]),
    "animrad_get_corner_radiance": (ctypes.c_int, [_scene_p, ctypes.c_uint32, ctypes.c_uint32, _floatp,
                                                   ctypes.c_size_t]),
    "animrad_get_corner_incoming": (ctypes.c_int, [_scene_p, ctypes.c_uint32, ctypes.c_uint32, _floatp,
                                                   ctypes.c_size_t]),
    "animrad_get_stats": (ctypes.c_int, [_scene_p, ctypes.POINTER(_Stats)]),
    "animrad_get_history": (ctypes.c_int, [_scene_p, ctypes.POINTER(_ShotRecord), ctypes.c_size_t,
                                           ctypes.POINTER(ctypes.c_size_t)]),
    "animrad_scene_write_file": (ctypes.c_int, [_scene_p, ctypes.c_char_p]),
    "animrad_estimate_memory": (ctypes.c_int, [ctypes.c_uint32, ctypes.POINTER(_MeshCounts), ctypes.c_uint32,
                                               ctypes.c_uint32, ctypes.POINTER(_Options), _u64p]),
    "animrad_memory_budget": (ctypes.c_uint64, []),
}

_library = None
_chosen_path: Optional[str] = None  # the add-on preferences' library, if any


def set_library_path(path: Optional[str]) -> None:
    """The library to load instead of the add-on's own (the add-on preferences); once a library is
    loaded it stays for the session."""
    global _chosen_path
    _chosen_path = path or None


def library_candidates() -> List[str]:
    """Where the library is looked for, in order."""
    chosen = os.environ.get("ANIMRAD_LIBRARY") or _chosen_path
    if chosen:
        return [chosen]  # an explicit choice: do not fall back silently
    return [os.path.join(_ADDON_DIR, "lib", _LIBRARY_NAME),
            os.path.join(os.path.dirname(_ADDON_DIR), "build", _LIBRARY_NAME)]


def load_library():
    global _library
    if _library is not None:
        return _library
    candidates = library_candidates()
    path = next((p for p in candidates if os.path.isfile(p)), None)
    if path is None:
        raise RadiosityError("the radiosity library was not found (looked for %s); build it with "
                             "'cmake -S . -B build && cmake --build build' or set ANIMRAD_LIBRARY"
                             % ", ".join(candidates))
    try:
        library = ctypes.CDLL(path, mode=_LOAD_MODE)
        for name, (restype, argtypes) in _SIGNATURES.items():
            function = getattr(library, name)
            function.restype = restype
            function.argtypes = argtypes
    except (OSError, AttributeError) as error:
        raise RadiosityError("cannot load the radiosity library %s: %s" % (path, error)) from None
    _check_abi(library, path)
    _library = library
    return library


def _check_abi(library, path: str) -> None:
    """Refuses a library of another version or struct layout than these mirrors: calls into it
    would read and write the wrong bytes."""
    number = library.animrad_version()
    found = (number // 10000, number // 100 % 100)
    if found != EXPECTED_VERSION:
        raise RadiosityError("the radiosity library %s is version %d.%d.%d; this add-on needs %d.%d.x: "
                             "install the add-on and the library from the same build"
                             % ((path, *found, number % 100) + EXPECTED_VERSION))
    for name, (structure, which) in STRUCTS.items():
        size = library.animrad_struct_size(which)
        if size != ctypes.sizeof(structure):
            raise RadiosityError("the radiosity library %s has a %d-byte %s, this add-on expects %d bytes: "
                                 "install the add-on and the library from the same build"
                                 % (path, size, name, ctypes.sizeof(structure)))


def limits() -> dict:
    """The library's limits and defaults (animrad_get_limits), by field name."""
    values = _sized(_Limits)
    result = load_library().animrad_get_limits(ctypes.byref(values))
    if result != OK:
        raise RadiosityError("cannot read the library's limits: %s"
                             % _text(load_library().animrad_result_string(result)), result)
    return {name: getattr(values, name) for name, _ in _Limits._fields_ if name != "struct_size"}


_UINT32_MAX = 2 ** 32 - 1


def estimate_memory(frame_count: int, meshes: List[dict], light_count: int, samples: int = 0,
                    patch_faces: int = 0, threads: int = 0):
    """(bytes, within the library's limits) that a solve of meshes (dicts of animrad_mesh_counts
    fields) over frame_count frames needs (animrad_estimate_memory). A count beyond 32 bits is not
    within the limits (bytes 0: the library's counts are 32-bit)."""
    sizes = ("vertex_count", "triangle_count", "corner_count", "face_count")
    if len(meshes) > _UINT32_MAX or any(m[key] > _UINT32_MAX for m in meshes for key in sizes):
        return 0, False
    counts = (_MeshCounts * max(len(meshes), 1))(*(_MeshCounts(**m) for m in meshes))
    options = _sized(_Options, samples=samples, patch_faces=patch_faces, threads=threads)
    estimate = ctypes.c_uint64()
    result = load_library().animrad_estimate_memory(frame_count, counts, len(meshes), light_count,
                                                    ctypes.byref(options), ctypes.byref(estimate))
    if result not in (OK, ERROR_LIMIT):
        raise RadiosityError("cannot estimate the memory of %d frames: %s"
                             % (frame_count, _text(load_library().animrad_result_string(result))), result)
    return estimate.value, result == OK


def memory_budget() -> int:
    """The most bytes a solve may use (animrad_memory_budget: physical memory or the process's limit)."""
    return load_library().animrad_memory_budget()


def _array(values, dtype, name: str) -> np.ndarray:
    array = np.ascontiguousarray(values, dtype=dtype)
    if array.size == 0:
        raise RadiosityError("%s is empty" % name, 1)
    return array


def _pointer(array: Optional[np.ndarray], pointer_type):
    return None if array is None else array.ctypes.data_as(pointer_type)


def _text(value: Optional[bytes]) -> str:
    return value.decode("utf-8", "replace") if value else ""


class Scene:
    """An animrad_scene. Use as a context manager or call close()."""

    def __init__(self, frame_count: int):
        self._handle = _scene_p()
        self._lib = load_library()
        self.frame_count = int(frame_count)
        result = self._lib.animrad_scene_create(ctypes.c_uint32(self.frame_count), ctypes.byref(self._handle))
        if result != OK:
            raise RadiosityError("cannot create a scene of %d frames: %s"
                                 % (self.frame_count, _text(self._lib.animrad_result_string(result))), result)
        self._corner_counts: List[int] = []

    def close(self) -> None:
        if self._handle:
            self._lib.animrad_scene_destroy(self._handle)
            self._handle = _scene_p()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def __del__(self):
        self.close()

    def _check(self, result: int) -> None:
        if result == OK:
            return
        message = _text(self._lib.animrad_scene_last_error(self._handle)) \
            or _text(self._lib.animrad_result_string(result))
        raise (RadiosityCancelled if result == ERROR_CANCELLED else RadiosityError)(message, result)

    def _per_frame(self, array: Optional[np.ndarray], single_ndim: int) -> int:
        return int(array is not None and array.ndim == single_ndim + 1)

    def _check_rgb_like(self, owner: str, name: str, array: Optional[np.ndarray], single_ndim: int) -> None:
        """The library trusts the lengths it derives from counts: check every array's shape here."""
        if array is None:
            return
        if array.shape[-1] != 3 or array.ndim not in (single_ndim, single_ndim + 1):
            raise RadiosityError("%s: %s has shape %s, expected (..., 3)" % (owner, name, array.shape), 1)
        if self._per_frame(array, single_ndim) and array.shape[0] != self.frame_count:
            raise RadiosityError("%s: %s is given for %d frames, the scene has %d"
                                 % (owner, name, array.shape[0], self.frame_count), 1)

    def add_mesh(self, name: str, triangle_vertices, triangle_corners, triangle_faces, positions,
                 corner_normals, reflectance, emission=None, presence=None, casts_shadows=True,
                 shadowed=True) -> int:
        """Adds a mesh. positions (V, 3) | (F, V, 3), corner_normals (C, 3) | (F, C, 3),
        reflectance and emission (N, 3) | (F, N, 3), presence (F,) or None; casts_shadows False for
        a mesh that blocks no light, shadowed False for one whose light nothing blocks. Returns its
        index."""
        triangle_vertices = _array(triangle_vertices, np.uint32, "triangle_vertices").reshape(-1, 3)
        triangle_corners = _array(triangle_corners, np.uint32, "triangle_corners").reshape(-1, 3)
        triangle_faces = _array(triangle_faces, np.uint32, "triangle_faces").reshape(-1)
        positions = _array(positions, np.float32, "positions")
        corner_normals = _array(corner_normals, np.float32, "corner_normals")
        reflectance = _array(reflectance, np.float32, "reflectance")
        emission = None if emission is None else _array(emission, np.float32, "emission")
        presence = None if presence is None else _array(presence, np.uint8, "presence")
        owner = "mesh '%s'" % name
        for label, array in (("positions", positions), ("corner_normals", corner_normals),
                             ("reflectance", reflectance), ("emission", emission)):
            self._check_rgb_like(owner, label, array, 2)
        if len(triangle_corners) != len(triangle_vertices) or len(triangle_faces) != len(triangle_vertices):
            raise RadiosityError("%s: triangle arrays of different lengths" % owner, 1)
        if self._per_frame(corner_normals, 2) != self._per_frame(positions, 2):
            raise RadiosityError("%s: normals must be given as often as positions" % owner, 1)
        if emission is not None and emission.shape[-2] != reflectance.shape[-2]:
            raise RadiosityError("%s: emission and reflectance cover different face counts" % owner, 1)
        if presence is not None and presence.shape != (self.frame_count,):
            raise RadiosityError("%s: presence needs one value per frame (%d)" % (owner, self.frame_count), 1)
        desc = _MeshDesc(
            name=name.encode("utf-8"),
            vertex_count=positions.shape[-2], triangle_count=len(triangle_vertices),
            corner_count=corner_normals.shape[-2], face_count=reflectance.shape[-2],
            triangle_vertices=_pointer(triangle_vertices, _u32p),
            triangle_corners=_pointer(triangle_corners, _u32p),
            triangle_faces=_pointer(triangle_faces, _u32p),
            positions=_pointer(positions, _floatp), corner_normals=_pointer(corner_normals, _floatp),
            positions_per_frame=self._per_frame(positions, 2),
            reflectance=_pointer(reflectance, _floatp), reflectance_per_frame=self._per_frame(reflectance, 2),
            emission=_pointer(emission, _floatp), emission_per_frame=self._per_frame(emission, 2),
            presence=_pointer(presence, _u8p), casts_no_shadows=not casts_shadows,
            shoots_unshadowed=not shadowed)
        index = ctypes.c_uint32()
        self._check(self._lib.animrad_scene_add_mesh(self._handle, ctypes.byref(desc), ctypes.byref(index)))
        self._corner_counts.append(desc.corner_count)
        return index.value

    def mesh_info(self, mesh_index: int) -> dict:
        info = _MeshInfo()
        self._check(self._lib.animrad_scene_get_mesh_info(self._handle, mesh_index, ctypes.byref(info)))
        return {name: getattr(info, name) for name, _ in _MeshInfo._fields_}

    def add_light(self, name: str, light_type: str, position, direction, intensity,
                  spot_angle: float = 0.0, spot_blend: float = 0.0, spot_falloff: str = 'NONE',
                  casts_shadows: bool = True) -> int:
        """Adds a light; position/direction (3,) | (F, 3) (both given as often), intensity (3,) | (F, 3);
        spot_falloff 'NONE' (flat inside the cone) or 'COSINE' (dimmed by the cosine to the axis);
        casts_shadows False: nothing blocks its light (Blender's Cast Shadow off)."""
        position = _array(position, np.float32, "position")
        direction = _array(direction, np.float32, "direction")
        intensity = _array(intensity, np.float32, "intensity")
        owner = "light '%s'" % name
        for label, array in (("position", position), ("direction", direction), ("intensity", intensity)):
            self._check_rgb_like(owner, label, array, 1)
        if position.shape != direction.shape:
            raise RadiosityError("%s: position and direction must be given as often" % owner, 1)
        desc = _LightDesc(name=name.encode("utf-8"), type=LIGHT_TYPES[light_type],
                          position=_pointer(position, _floatp), direction=_pointer(direction, _floatp),
                          transform_per_frame=self._per_frame(position, 1),
                          intensity=_pointer(intensity, _floatp), intensity_per_frame=self._per_frame(intensity, 1),
                          spot_angle=spot_angle, spot_blend=spot_blend, spot_falloff=SPOT_FALLOFFS[spot_falloff],
                          casts_no_shadows=not casts_shadows)
        return self._add_light(desc)

    def add_distant_set(self, name: str, directions, intensity) -> int:
        """Adds directions (D, 3), the ways their light travels, as one light of intensity (D, 3)
        or (F, D, 3) per direction: a world's light as D suns shot at once."""
        directions = _array(directions, np.float32, "directions")
        intensity = _array(intensity, np.float32, "intensity")
        owner = "light '%s'" % name
        self._check_rgb_like(owner, "directions", directions, 2)
        self._check_rgb_like(owner, "intensity", intensity, 2)
        if directions.ndim != 2 or intensity.shape[-2] != len(directions):
            raise RadiosityError("%s: directions %s and intensity %s do not match" % (owner, directions.shape,
                                                                                      intensity.shape), 1)
        desc = _LightDesc(name=name.encode("utf-8"), type=LIGHT_TYPES['DISTANT_SET'],
                          direction=_pointer(directions, _floatp), intensity=_pointer(intensity, _floatp),
                          intensity_per_frame=self._per_frame(intensity, 2), direction_count=len(directions))
        return self._add_light(desc)

    def _add_light(self, desc: "_LightDesc") -> int:
        index = ctypes.c_uint32()
        self._check(self._lib.animrad_scene_add_light(self._handle, ctypes.byref(desc), ctypes.byref(index)))
        return index.value

    def warnings(self) -> List[str]:
        count = self._lib.animrad_scene_warning_count(self._handle)
        return [_text(self._lib.animrad_scene_warning(self._handle, i)) for i in range(count)]

    def solve(self, mode: str = 'SIMULTANEOUS', tolerance: float = 0.0, max_shots: int = 0,
              samples: int = 0, patch_faces: int = 0, threads: int = 0, seed: int = 0, ambient: bool = False,
              progress: Optional[Callable[[float, int, float], bool]] = None) -> None:
        """Solves every frame. progress(fraction, shots, residual) returning True cancels; the solve
        then raises RadiosityCancelled (partial results stay readable). An exception in progress
        (KeyboardInterrupt too) cancels, and solve() raises it. The GIL is released while
        the library runs, so this may run on a worker thread."""
        raised = []

        def on_progress(_user_data, fraction, shots, residual):
            try:
                return 1 if progress(fraction, shots, residual) else 0
            except BaseException as error:  # must not unwind through C: cancel, and raise it once the solve returns
                raised.append(error)
                return 1
        callback = _PROGRESS_FN(on_progress) if progress is not None else _PROGRESS_FN()
        options = _sized(_Options, mode=MODES[mode], max_shots=max_shots, tolerance=tolerance, samples=samples,
                         patch_faces=patch_faces, threads=threads, seed=seed, ambient=int(bool(ambient)),
                         progress=callback)
        result = self._lib.animrad_solve(self._handle, ctypes.byref(options))
        if raised:
            raise raised[0]
        self._check(result)

    def corner_radiance(self, mesh_index: int, frame: int) -> np.ndarray:
        """(C, 3) float32 outgoing radiance of every corner of a mesh in a frame."""
        return self._corner_values(self._lib.animrad_get_corner_radiance, mesh_index, frame)

    def corner_incoming(self, mesh_index: int, frame: int) -> np.ndarray:
        """(C, 3) float32 incoming light (irradiance / pi) of every corner of a mesh in a frame."""
        return self._corner_values(self._lib.animrad_get_corner_incoming, mesh_index, frame)

    def _corner_values(self, query, mesh_index: int, frame: int) -> np.ndarray:
        if not 0 <= mesh_index < len(self._corner_counts):
            raise RadiosityError("there is no mesh %d (the scene has %d)" % (mesh_index, len(self._corner_counts)), 1)
        out = np.empty((self._corner_counts[mesh_index], 3), dtype=np.float32)
        self._check(query(self._handle, mesh_index, frame, _pointer(out, _floatp), out.size))
        return out

    def stats(self) -> dict:
        stats = _sized(_Stats)
        self._check(self._lib.animrad_get_stats(self._handle, ctypes.byref(stats)))
        return {name: getattr(stats, name) for name, _ in _Stats._fields_ if name != "struct_size"}

    def history(self) -> np.ndarray:
        """(S, 3) float64 array of [shot number (1-based), seconds, relative residual]."""
        count = ctypes.c_size_t()
        self._check(self._lib.animrad_get_history(self._handle, None, 0, ctypes.byref(count)))
        records = (_ShotRecord * count.value)()
        self._check(self._lib.animrad_get_history(self._handle, records, count.value, ctypes.byref(count)))
        history = np.empty((count.value, 3), dtype=np.float64)
        for i, record in enumerate(records[:count.value]):
            history[i] = (i + 1, record.seconds, record.relative)
        return history

    def write_file(self, path: str) -> None:
        self._check(self._lib.animrad_scene_write_file(self._handle, os.fsencode(path)))
