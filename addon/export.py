"""Gathers the evaluated scene over a frame range into SceneData (touches bpy).

Every frame is evaluated through the depsgraph (modifiers, armatures, shape keys, constraints,
parenting). Topology is read once per object; per frame only world-space coordinates, split corner
normals, visibility and animated material values. An object is static when cheap checks show
nothing can move it, or when its coordinates are identical in every frame it renders in.
"""
from typing import Dict, Generator, List, Optional, Tuple

import numpy as np

from . import geometry, lights, textures, world
from .display_names import DISPLAY_MODIFIER_NAME
from .materials import FALLBACK_REFLECTANCE, MaterialReader, has_animation, is_animated
from .scene_data import BakeError, EvaluatedSurface, MeshData, SceneData, collapse_constant

GEOMETRY_TYPES = ('MESH', 'CURVE', 'SURFACE', 'FONT', 'META')


def certainly_static(obj) -> bool:
    """True when nothing in the frame range can change the object's evaluated geometry."""
    while obj is not None:
        data = obj.data
        if (has_animation(obj) or has_animation(data) or len(obj.constraints) > 0
                or getattr(obj, "rigid_body", None) is not None
                or any(m.name != DISPLAY_MODIFIER_NAME for m in obj.modifiers)
                or has_animation(getattr(data, "shape_keys", None))):
            return False
        obj = obj.parent
    return True


def renders(obj) -> bool:
    """Whether the object shows in a render of the current frame (object and collection toggles)."""
    return not obj.hide_render and any(not c.hide_render for c in obj.users_collection)


def _ints(collection, attribute: str, count: int) -> np.ndarray:
    values = np.empty(count, dtype=np.int32)
    collection.foreach_get(attribute, values)
    return values


def _floats(collection, attribute: str, count: int) -> np.ndarray:
    values = np.empty(count, dtype=np.float32)
    collection.foreach_get(attribute, values)
    return values


def _corner_normals(mesh) -> np.ndarray:
    count = len(mesh.loops) * 3
    if hasattr(mesh, "corner_normals"):  # Blender 4.1+
        return _floats(mesh.corner_normals, "vector", count).reshape(-1, 3)
    mesh.calc_normals_split()
    return _floats(mesh.loops, "normal", count).reshape(-1, 3)


def _is_open(mesh) -> bool:
    """Whether the mesh's surface has a boundary or a non-manifold edge (a single plane, an open box,
    a wall meeting a floor in one mesh): then its faces' backs can see light, as in Cycles."""
    if not len(mesh.loops):
        return False
    uses = np.bincount(_ints(mesh.loops, "edge_index", len(mesh.loops)), minlength=len(mesh.edges))
    return bool(((uses == 1) | (uses > 2)).any())


def back_side(front: MeshData) -> MeshData:
    """The back of an open surface as a mesh of its own: the same faces wound the other way with the
    normals reversed, so it receives, reflects and emits on the other side (Cycles shades both). It
    blocks no light: the front already does, in the same place."""
    reverse = [0, 2, 1]  # vertices and corners together: each corner keeps its vertex
    return MeshData(name=front.name + " (back)", triangle_vertices=front.triangle_vertices[:, reverse].copy(),
                    triangle_corners=front.triangle_corners[:, reverse].copy(), triangle_faces=front.triangle_faces,
                    positions=front.positions, corner_normals=-front.corner_normals,
                    reflectance=front.reflectance, emission=front.emission, presence=front.presence,
                    write_back=False, casts_shadows=False, back_of=front.name,
                    textured_materials=front.textured_materials)


def _mesh_counts(mesh, moving: bool, animated: bool) -> dict:
    """Sizes for the memory estimate (animrad_mesh_counts) of an evaluated mesh (None: no mesh)."""
    face_triangles = np.maximum(_ints(mesh.polygons, "loop_total", len(mesh.polygons)) - 2, 0) \
        if mesh is not None else np.zeros(0, dtype=np.int32)
    vertex_count, corner_count = (len(mesh.vertices), len(mesh.loops)) if mesh is not None else (0, 0)
    sides = 2 if mesh is not None and _is_open(mesh) else 1  # the back is a mesh of its own
    return {"vertex_count": sides * vertex_count, "triangle_count": sides * int(face_triangles.sum()),
            "corner_count": sides * corner_count, "face_count": sides * len(face_triangles),
            "largest_face_triangles": int(face_triangles.max(initial=0)), "positions_per_frame": moving,
            "reflectance_per_frame": animated, "has_emission": True, "emission_per_frame": animated,
            "has_presence": moving}


class _MeshTrack:
    """One geometry object's data over the frame range: an object of the scene, or one instance of
    an object (instancer set: a collection, Geometry Nodes or particle instance)."""

    def __init__(self, obj, frame_count: int, name: Optional[str] = None, instancer=None):
        self.obj = obj
        self.name = name or obj.name
        self.instancer = instancer
        self.static = certainly_static(obj) and (instancer is None or certainly_static(instancer))
        self.present = np.zeros(frame_count, dtype=np.uint8)
        self.positions: List[Optional[np.ndarray]] = [None] * frame_count
        self.normals: List[Optional[np.ndarray]] = [None] * frame_count
        self.slot_surfaces: List[Optional[np.ndarray]] = [None] * frame_count  # (S, 2, 3)
        self.topology = None
        self.flipped = False
        self.two_sided = False
        self.slots = []
        self.empty = False
        self.problem: Optional[str] = None  # why it cannot be baked; it is then read no further
        self.evaluated_surface: Optional[EvaluatedSurface] = None
        self.face_reflectance = None  # (faces, values): image-textured faces, each its texture's mean
        self.textured_materials: Tuple[str, ...] = ()  # MeshData.textured_materials

    def sample(self, evaluated_obj, frame_index: int, frame: int, surfaces, matrix=None) -> None:
        """Reads the evaluated object in a frame it renders in (matrix: an instance's own)."""
        self.present[frame_index] = 1
        if self.topology is not None and self.static:
            self._sample_surfaces(frame_index, frame, surfaces)
            return
        mesh = evaluated_obj.to_mesh()
        try:
            self._read(mesh, evaluated_obj, frame_index, frame, surfaces,
                       np.array(matrix if matrix is not None else evaluated_obj.matrix_world, dtype=np.float64))
        finally:
            evaluated_obj.to_mesh_clear()

    def _sample_surfaces(self, frame_index: int, frame: int, surfaces) -> None:
        if not self.empty:
            self.slot_surfaces[frame_index] = surfaces(self.name, self.slots, frame)

    def _read(self, mesh, evaluated_obj, frame_index: int, frame: int, surfaces, matrix: np.ndarray) -> None:
        loop_vertices = _ints(mesh.loops, "vertex_index", len(mesh.loops))
        if self.topology is None:
            self._read_topology(mesh, evaluated_obj, matrix, loop_vertices)
            if not self.empty:
                self.face_reflectance, self.textured_materials = surfaces.face_textures(
                    self.name, self.slots, mesh, self.topology, matrix)
        elif (len(mesh.vertices) != self.vertex_count or not np.array_equal(loop_vertices, self.loop_vertices)):
            raise BakeError("object '%s': its topology changes over the frame range (frame %d has %d vertices "
                            "and %d face corners instead of %d and %d); apply the modifier that changes it or "
                            "bake the animation to shape keys"
                            % (self.name, frame, len(mesh.vertices), len(loop_vertices), self.vertex_count,
                               len(self.loop_vertices)))
        self._sample_surfaces(frame_index, frame, surfaces)
        if self.empty:  # still read every frame: a modifier may give it faces later (then it is refused)
            return
        if geometry.flips_winding(matrix) != self.flipped:
            raise BakeError("object '%s': its scale changes sign over the frame range; keep it mirrored or "
                            "unmirrored throughout" % self.name)
        positions = _floats(mesh.vertices, "co", len(mesh.vertices) * 3).reshape(-1, 3)
        self.positions[frame_index] = geometry.transform_points(matrix, positions)
        self.normals[frame_index] = geometry.transform_normals(matrix, _corner_normals(mesh))

    def _read_topology(self, mesh, evaluated_obj, matrix: np.ndarray, loop_vertices: np.ndarray) -> None:
        self.vertex_count = len(mesh.vertices)
        self.loop_vertices = loop_vertices
        self.flipped = geometry.flips_winding(matrix)
        self.two_sided = _is_open(mesh)
        mesh.calc_loop_triangles()
        triangle_count = len(mesh.loop_triangles)
        self.slots = [slot.material.original if slot.material else None for slot in evaluated_obj.material_slots]
        if triangle_count == 0:
            self.empty = True
            self.topology = {}
            return
        order = [0, 2, 1] if self.flipped else [0, 1, 2]  # keep the geometric normal on the normals' side
        face_material = _ints(mesh.polygons, "material_index", len(mesh.polygons))
        self.topology = {
            "triangle_vertices": _ints(mesh.loop_triangles, "vertices", triangle_count * 3).reshape(-1, 3)[:, order],
            "triangle_corners": _ints(mesh.loop_triangles, "loops", triangle_count * 3).reshape(-1, 3)[:, order],
            "triangle_faces": _ints(mesh.loop_triangles, "polygon_index", triangle_count),
            "face_slot": np.clip(face_material, 0, max(len(self.slots) - 1, 0)),
        }
        self.corner_count = len(mesh.loops)
        # Apart from the mesh where its corners are not the object's, or where other objects share
        # it (linked duplicates): each object's bake is its own.
        # A mesh linked from a library cannot take attributes: its object's bake is kept beside it too.
        if self.writes_back and (len(self.obj.data.loops) != self.corner_count or self.obj.data.users > 1
                                 or self.obj.data.library is not None):
            self.evaluated_surface = EvaluatedSurface(
                positions=_floats(mesh.vertices, "co", len(mesh.vertices) * 3).reshape(-1, 3),
                corner_vertices=loop_vertices, face_sizes=_ints(mesh.polygons, "loop_total", len(mesh.polygons)))

    @property
    def writes_back(self) -> bool:
        """Whether the results are stored: a mesh object's own; an instance's data is shared, and an
        object linked from a library cannot take the display modifier."""
        return self.obj.type == 'MESH' and self.instancer is None and self.obj.library is None

    def counts(self, depsgraph) -> dict:
        """Sizes for the memory estimate (animrad_mesh_counts), from the object as evaluated in the
        current frame; everything is assumed to change per frame unless the object is certainly static."""
        evaluated = self.obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()  # None when the object cannot give a mesh (nothing to bake then)
        try:
            return _mesh_counts(mesh, not self.static, _animated_slots(self.obj))
        finally:
            evaluated.to_mesh_clear()

    def finish(self) -> Optional[MeshData]:
        if not self.present.any() or self.empty or self.topology is None:
            return None
        present_frames = np.flatnonzero(self.present)
        if self.static:
            positions, normals = self.positions[present_frames[0]], self.normals[present_frames[0]]
        else:
            positions = collapse_constant(self._filled(self.positions), self.present)
            normals = collapse_constant(self._filled(self.normals), self.present) if positions.ndim == 2 \
                else self._filled(self.normals)
            if normals.ndim != positions.ndim:
                normals = self._filled(self.normals)
        surfaces = collapse_constant(self._filled(self.slot_surfaces), self.present)  # (S, 2, 3) or (F, S, 2, 3)
        per_face = np.take(surfaces, self.topology["face_slot"], axis=-3)
        reflectance = np.ascontiguousarray(per_face[..., 0, :])
        if self.face_reflectance is not None:
            faces, values = self.face_reflectance
            reflectance[..., faces, :] = values
        emission = np.ascontiguousarray(per_face[..., 1, :])
        return MeshData(name=self.name,
                        triangle_vertices=self.topology["triangle_vertices"].astype(np.uint32),
                        triangle_corners=self.topology["triangle_corners"].astype(np.uint32),
                        triangle_faces=self.topology["triangle_faces"].astype(np.uint32),
                        positions=positions, corner_normals=normals, reflectance=reflectance,
                        emission=emission if emission.any() else None,
                        presence=None if self.present.all() else self.present.copy(),
                        write_back=self.writes_back, evaluated_surface=self.evaluated_surface,
                        casts_shadows=getattr(self.obj, "visible_shadow", True),  # Cycles' Shadow ray visibility
                        textured_materials=self.textured_materials)

    def _filled(self, per_frame: List[Optional[np.ndarray]]) -> np.ndarray:
        """Stacks per-frame arrays; absent frames repeat the nearest earlier (else later) present frame.
        The library ignores an absent mesh, so these values are never used."""
        present_frames = np.flatnonzero(self.present)
        source = np.maximum.accumulate(np.where(self.present.astype(bool), np.arange(len(self.present)), -1))
        source[source < 0] = present_frames[0]
        return np.stack([per_frame[i] for i in source])


def _animated_slots(obj) -> bool:
    return any(slot.material is not None and is_animated(slot.material) for slot in obj.material_slots)


def _instances(depsgraph):
    """(key, instancer, instance) for each geometry instance that renders in this evaluation; the key
    follows an instance from frame to frame. instance is only valid until the next one."""
    for instance in depsgraph.object_instances:
        if not instance.is_instance or instance.object.type not in GEOMETRY_TYPES:
            continue
        instancer = instance.parent.original
        if renders(instancer):
            yield (instancer.name, instance.object.original.name, tuple(instance.persistent_id)), instancer, instance


def _instance_counts(depsgraph) -> Dict[str, dict]:
    """_mesh_counts of every instance in the current frame, for the memory estimate."""
    counts = {}
    for key, _instancer, instance in _instances(depsgraph):
        mesh = instance.object.to_mesh()
        try:
            counts[repr(key)] = _mesh_counts(mesh, True, _animated_slots(instance.object))
        finally:
            instance.object.to_mesh_clear()
    return counts


def _read_or_note(track, read, *arguments) -> None:
    """read(*arguments) for a track still without a problem; a BakeError becomes its problem, and the
    track is read no further (every problem of the scene is reported at the end)."""
    if track.problem is None:
        try:
            read(*arguments)
        except BakeError as error:
            track.problem = str(error)


class _InstanceTracks:
    """A track per instance, found again in each frame by its key, and how many each instancer has."""

    def __init__(self, frame_count: int):
        self._frame_count = frame_count
        self.tracks: Dict[tuple, _MeshTrack] = {}
        self.per_instancer: Dict[str, int] = {}

    def sample(self, depsgraph, frame_index: int, frame: int, surfaces) -> None:
        for key, instancer, instance in _instances(depsgraph):
            track = self.tracks.get(key)
            if track is None:
                number = self.per_instancer[instancer.name] = self.per_instancer.get(instancer.name, 0) + 1
                name = "%s: instance %d (%s)" % (instancer.name, number, instance.object.original.name)
                track = self.tracks[key] = _MeshTrack(instance.object.original, self._frame_count, name=name,
                                                      instancer=instancer)
            _read_or_note(track, track.sample, instance.object, frame_index, frame, surfaces, instance.matrix_world)

    def warn(self, scene_data: SceneData) -> None:
        for name, count in self.per_instancer.items():
            scene_data.warn("object '%s': its instances (%d) light and shadow the scene but keep no baked light of "
                            "their own (Object > Apply > Make Instances Real bakes them)" % (name, count))


class _RenderEvaluation:
    """While the frames are read, the objects' modifiers evaluate as they render: each one shown where
    it renders, subdivision at its render levels (a bake is of what renders, and the depsgraph
    Python can read is the viewport's). restore() puts every setting back."""

    _LEVELS = ('SUBSURF', 'MULTIRES')

    def __init__(self, objects):
        self._saved = []
        for obj in objects:
            if obj.library is not None:
                continue  # linked: its modifiers cannot be changed (and render as they are shown)
            for modifier in obj.modifiers:
                if modifier.name == DISPLAY_MODIFIER_NAME:
                    continue
                levels = modifier.levels if modifier.type in self._LEVELS else None
                self._saved.append((modifier, modifier.show_viewport, levels))
                if modifier.show_viewport != modifier.show_render:
                    modifier.show_viewport = modifier.show_render
                if levels is not None and levels != modifier.render_levels:
                    modifier.levels = modifier.render_levels

    def restore(self) -> None:
        for modifier, shown, levels in reversed(self._saved):
            if modifier.show_viewport != shown:
                modifier.show_viewport = shown
            if levels is not None and modifier.levels != levels:
                modifier.levels = levels
        self._saved = []


class _SurfaceCache:
    """(S, 2, 3) reflectance/emission per material slot; animated materials read once per frame."""

    def __init__(self, reader: MaterialReader, scene_data: SceneData):
        self._reader = reader
        self._scene_data = scene_data
        self._static: Dict[str, np.ndarray] = {}
        self._frame = None
        self._animated: Dict[str, np.ndarray] = {}
        self.depsgraph = None

    def _surface(self, material, frame: int) -> np.ndarray:
        key = material.name_full
        if not is_animated(material):
            cache = self._static
        else:
            if self._frame != frame:
                self._frame, self._animated = frame, {}
            cache = self._animated
        if key not in cache:
            evaluated = material.evaluated_get(self.depsgraph)
            cache[key] = np.stack(self._reader.surface(evaluated)).astype(np.float32)
        return cache[key]

    def face_textures(self, object_name: str, slots, mesh, topology: dict, matrix: np.ndarray):
        """(faces, (n, 3) reflectances) for the faces whose material's reflectance is an image
        texture on a UV map (materials.BaseTexture), each the texture's mean over the face, or None
        when there are none; and the names of those materials the display can texture per pixel
        (those without emission, whose light is all reflected). UVs are read once: they are taken
        not to change over the frames."""
        found = [(slot, self._reader.base_texture(m)) for slot, m in enumerate(slots) if m is not None]
        found = [(slot, texture) for slot, texture in found if texture is not None]
        if not found:
            return None, ()
        positions = geometry.transform_points(matrix, _floats(mesh.vertices, "co", len(mesh.vertices) * 3).reshape(-1, 3))
        corners, triangle_face = topology["triangle_corners"], topology["triangle_faces"]
        a, b, c = (positions[topology["triangle_vertices"][:, k]] for k in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        face_slot = topology["face_slot"]
        all_faces, all_values, textured = [], [], []
        for slot, texture in found:
            layer = mesh.uv_layers.get(texture.uv_map) if texture.uv_map else \
                next((layer for layer in mesh.uv_layers if layer.active_render), None)
            stored = self._reader.image(texture.image)
            if layer is None or stored is None:
                why = ("it has no UV map '%s'" % texture.uv_map if texture.uv_map else "it has no UV map") \
                    if layer is None else "the image has no pixels (is its file missing?)"
                self._scene_data.warn("object '%s': %s, so image texture '%s' counts as its average color"
                                      % (object_name, why, texture.image.name))
                continue
            uv = _floats(layer.data, "uv", len(layer.data) * 2).reshape(-1, 2).astype(np.float64)
            chosen = np.flatnonzero(face_slot[triangle_face] == slot)
            averages = textures.face_averages(stored[0], stored[1], texture.closest, texture.repeat, uv[corners[chosen]],
                                              triangle_face[chosen], area[chosen], len(face_slot))
            faces = np.flatnonzero(face_slot == slot)
            all_faces.append(faces)
            all_values.append(averages[faces])
            if not self._reader.surface(slots[slot])[1].any():
                textured.append(slots[slot].name)
        if not all_faces:
            return None, ()
        return (np.concatenate(all_faces), np.concatenate(all_values).astype(np.float32)), tuple(textured)

    def __call__(self, object_name: str, slots, frame: int) -> np.ndarray:
        if not slots or None in slots:
            self._scene_data.warn("object '%s' has %s; those faces are diffuse gray %.1f"
                                  % (object_name, "an empty material slot" if slots else "no material",
                                     FALLBACK_REFLECTANCE))
        fallback = np.stack(self._reader.surface(None))
        return np.stack([self._surface(m, frame) if m is not None else fallback
                         for m in slots or [None]]).astype(np.float32)


def _first_frame_positions(mesh: MeshData) -> np.ndarray:
    return mesh.positions.reshape(-1, mesh.positions.shape[-2], 3)[0].astype(np.float64)


def _light_sources(scene_data: SceneData):
    """The points that give light, in the first frame, (K, 3), and the index of the mesh each is a
    vertex of (-1 for point and spot lights): the lights and every emitting mesh's vertices."""
    points = [light.position.reshape(-1, 3)[0] for light in scene_data.lights if light.type != 'SUN']
    owners = [-1] * len(points)
    for index, mesh in enumerate(scene_data.meshes):
        if mesh.emission is not None:
            vertices = _first_frame_positions(mesh)
            points.extend(vertices)
            owners.extend([index] * len(vertices))
    return np.array(points, dtype=np.float64).reshape(-1, 3), np.array(owners, dtype=np.int64)


def _warn_about_inside_out(scene_data: SceneData) -> None:
    """A closed mesh with its faces pointing out (a scaled default cube used as a room) that holds
    the light bakes black inside: only a face's front takes light here, where Cycles lights both."""
    points, owners = _light_sources(scene_data)
    open_meshes = {mesh.back_of for mesh in scene_data.meshes if mesh.back_of is not None}  # _is_open's verdict
    for index, mesh in enumerate(scene_data.meshes):
        sources = points[owners != index]  # an emitter is not inside itself
        if not mesh.write_back or mesh.name in open_meshes or not len(sources) or not len(mesh.triangle_vertices):
            continue  # an open surface has no inside to speak of
        positions = _first_frame_positions(mesh)
        triangles = mesh.triangle_vertices.reshape(-1, 3)
        a, b, c = (positions[triangles[:, k]] for k in range(3))
        if np.einsum("ij,ij->", a, np.cross(b, c)) <= 0.0:
            continue  # faces point inwards (a room) or the volume is empty
        lo, hi = positions.min(axis=0), positions.max(axis=0)
        inside = ((sources > lo) & (sources < hi)).all(axis=1)
        if inside.any():
            scene_data.warn("object '%s' is closed with its faces pointing out, and light is given inside it: "
                            "only the front of a face takes light, so its inside bakes black (Cycles lights "
                            "both sides); flip its normals (Edit Mode > Mesh > Normals > Flip) if it is a room"
                            % mesh.name)


def _warn_about_linked(tracks: List[_MeshTrack], scene_data: SceneData) -> None:
    """What a library's data keeps of the bake: a local object's linked mesh keeps it beside it (a
    carrier), a linked object none."""
    for track in tracks:
        obj = track.obj
        if track.instancer is not None or obj.type != 'MESH' or track.problem is not None:
            continue
        if obj.library is not None:
            scene_data.warn("object '%s' is linked from %s: it lights and shadows the bake but cannot keep its own "
                            "light; make a library override of it (Object > Library Override > Make) to bake it too"
                            % (track.name, obj.library.filepath))
        elif obj.data.library is not None:
            scene_data.warn("object '%s': its mesh '%s' is linked from %s, so its bake is kept beside the mesh and "
                            "shown in Material Preview and renders (where its materials can be edited, or with "
                            "the material override), not in Solid mode" % (track.name, obj.data.name,
                                                                            obj.data.library.filepath))


def _refuse(problems: List[str]) -> None:
    """One error for every problem found, so the user fixes them all before baking again."""
    if len(problems) == 1:
        raise BakeError(problems[0])
    if problems:
        raise BakeError("%d problems stop the bake:\n%s" % (len(problems), "\n".join("- " + p for p in problems)))


def held_bytes(counts: dict, frame_count: int) -> int:
    """What the export itself holds of an object besides the library's copy: per-frame positions and
    normals (float32 xyz) in per-frame lists and once more stacked."""
    if not counts["positions_per_frame"]:
        return 0
    return 2 * 12 * (counts["vertex_count"] + counts["corner_count"]) * frame_count


def gather(context, frames: List[int], check_memory=None) -> Generator[int, None, SceneData]:
    """Evaluates the frames (bake_job.frame_range_problem has checked them) one at a time, so a caller
    can keep Blender responsive in between (the modal bake): yields the number of frames read after
    each one and returns the scene data. Closing the generator early, like finishing it, restores the
    current frame.

    check_memory({object name: counts}, light count), when given, runs before any frame is read and
    raises BakeError when the bake would not fit in memory."""
    scene, view_layer = context.scene, context.view_layer
    scene_data = SceneData(frames=list(frames))
    surfaces = _SurfaceCache(MaterialReader(scene_data.warn), scene_data)
    view_layer.update()  # objects linked since the last update are not listed before it
    objects = list(view_layer.objects)
    tracks = [_MeshTrack(o, len(frames)) for o in objects if o.type in GEOMETRY_TYPES]
    light_tracks = [lights.LightTrack(o) for o in objects if lights.is_exported_light(o)]
    world_track = world.WorldTrack(scene, scene_data.warn)
    instances = _InstanceTracks(len(frames))
    saved_frame, saved_subframe = scene.frame_current, scene.frame_subframe
    render_evaluation = _RenderEvaluation([track.obj for track in tracks])
    try:
        if check_memory is not None:
            depsgraph = context.evaluated_depsgraph_get()
            counts = {t.name: t.counts(depsgraph) for t in tracks if renders(t.obj)}
            counts.update(_instance_counts(depsgraph))
            check_memory(counts, len(light_tracks) + world_track.light_count)
        for frame_index, frame in enumerate(frames):
            scene.frame_set(frame)
            depsgraph = context.evaluated_depsgraph_get()
            surfaces.depsgraph = depsgraph
            for track in tracks:
                if track.problem is not None or not renders(track.obj):
                    continue
                evaluated = track.obj.evaluated_get(depsgraph)
                if not evaluated.is_evaluated:
                    scene_data.warn("object '%s' renders but is disabled in viewports, so it is left out of "
                                    "the bake in those frames; enable it in viewports" % track.name)
                    continue
                _read_or_note(track, track.sample, evaluated, frame_index, frame, surfaces)
            instances.sample(depsgraph, frame_index, frame, surfaces)
            for track in light_tracks:
                _read_or_note(track, track.sample, track.obj.evaluated_get(depsgraph), renders(track.obj))
            world_track.sample(depsgraph)
            yield frame_index + 1
    finally:
        world_track.close()
        render_evaluation.restore()
        scene.frame_set(saved_frame, subframe=saved_subframe)
    instances.warn(scene_data)
    tracks += list(instances.tracks.values())
    problems = [track.problem for track in tracks + light_tracks if track.problem is not None]
    for track in tracks:
        if track.problem is not None:
            continue
        mesh = track.finish()
        if mesh is not None:
            scene_data.meshes.append(mesh)
            if track.instancer is None and not getattr(track.obj, "visible_diffuse", True):  # Cycles' Diffuse rays
                scene_data.warn("object '%s' is invisible to diffuse rays in Cycles, but the bake lets it reflect "
                                "and block light" % track.name)
            if track.two_sided:
                scene_data.meshes.append(back_side(mesh))
            if not mesh.write_back and track.instancer is None and track.obj.library is None:
                scene_data.warn("object '%s' is a %s: it takes part in the bake but gets no attributes "
                                "(convert it to a mesh to keep its result)" % (track.name, track.obj.type.lower()))
        elif track.empty and track.name not in instances.per_instancer:
            scene_data.warn("object '%s' has no faces and is left out of the bake" % track.name)
    _refuse(problems)
    _warn_about_linked(tracks, scene_data)
    for track in light_tracks:
        light = track.finish()
        if isinstance(light, MeshData):
            scene_data.meshes.append(light)
        elif light is not None:
            scene_data.lights.append(light)
    world_light = world_track.finish()
    if world_light is not None:
        scene_data.distant_sets.append(world_light)
    scene_data.lights += world_track.suns()
    _warn_about_inside_out(scene_data)
    if not any(m.write_back for m in scene_data.meshes):
        raise BakeError("nothing to bake: no mesh object renders in frames %d..%d" % (frames[0], frames[-1]))
    emitting = (any(m.emission is not None for m in scene_data.meshes)
                or any(light.intensity.any() for light in scene_data.lights + scene_data.distant_sets))
    if not emitting:  # the bake would be black: refuse rather than write it
        raise BakeError("nothing emits light in frames %d..%d, so the bake of %s would be black: add a light with "
                        "power, or a material with an Emission strength above 0, that renders in those frames"
                        % (frames[0], frames[-1],
                           ", ".join("'%s'" % m.name for m in scene_data.meshes if m.write_back)))
    return scene_data
