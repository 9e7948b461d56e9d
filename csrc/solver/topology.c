/*
 * The solver's topology (docs/ALGORITHM.md §1, §2): the ray tracing scenes, the faces with their
 * valid triangles and corners, areas per geo frame and the receivers, built once per scene (the
 * scene is frozen by then) and kept across solves.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csr.h"
#include "geometry.h"
#include "solver.h"
#include "util.h"

/* Areas of corners and faces per geo frame, and each corner's face. */
static bool build_mesh_areas(const mesh *m, uint32_t frames, mesh_solver *ms)
{
    const animrad_mesh_desc *d = &m->desc;
    ms->geo_frames = d->positions_per_frame ? frames : 1;
    ms->corner_face = animrad_calloc(d->corner_count, sizeof *ms->corner_face);
    ms->corner_area = animrad_calloc((size_t)d->corner_count * ms->geo_frames, sizeof *ms->corner_area);
    ms->face_area = animrad_calloc((size_t)d->face_count * ms->geo_frames, sizeof *ms->face_area);
    ms->corner_receiver = animrad_calloc(d->corner_count, sizeof *ms->corner_receiver);
    if (!ms->corner_face || !ms->corner_area || !ms->face_area || !ms->corner_receiver)
        return false;
    for (uint32_t c = 0; c < d->corner_count; c++) {
        ms->corner_face[c] = UINT32_MAX;
        ms->corner_receiver[c] = ANIMRAD_NO_RECEIVER;
    }
    for (uint32_t t = 0; t < d->triangle_count; t++) {
        for (int k = 0; k < 3; k++)
            ms->corner_face[m->triangle_corners[3 * (size_t)t + k]] = m->triangle_faces[t];
        if (!m->triangle_valid[t])
            continue;
        for (uint32_t g = 0; g < ms->geo_frames; g++) {
            double v[9], normal[3];
            triangle_corners_double(m, g, t, v);
            double area = triangle_normal(v, normal);
            for (int k = 0; k < 3; k++)
                ms->corner_area[(size_t)g * d->corner_count + m->triangle_corners[3 * (size_t)t + k]] += area / 3;
            ms->face_area[(size_t)g * d->face_count + m->triangle_faces[t]] += area;
        }
    }
    return true;
}

bool mesh_face_triangles(const mesh *m, csr *out)
{
    const animrad_mesh_desc *d = &m->desc;
    if (!csr_alloc(out, d->face_count, d->triangle_count))
        return false;
    for (uint32_t tri = 0; tri < d->triangle_count; tri++)
        if (m->triangle_valid[tri])
            csr_count(out, m->triangle_faces[tri]);
    csr_begin(out, d->face_count);
    for (uint32_t tri = 0; tri < d->triangle_count; tri++)
        if (m->triangle_valid[tri])
            csr_place(out, m->triangle_faces[tri], tri);
    return true;
}

/* One mesh's faces: their valid triangles and their corners, appended to the global lists. */
static bool build_mesh_faces(topology *t, uint32_t mesh_index, uint32_t *next_tri, uint32_t *next_corner)
{
    const mesh *m = &t->scene_meshes[mesh_index];
    const mesh_solver *ms = &t->meshes[mesh_index];
    const animrad_mesh_desc *d = &m->desc;
    csr tris = {0}, corners = {0};
    if (!mesh_face_triangles(m, &tris) || !csr_alloc(&corners, d->face_count, d->corner_count)) {
        csr_free(&tris);
        return false;
    }
    for (uint32_t c = 0; c < d->corner_count; c++)
        if (ms->corner_face[c] != UINT32_MAX)
            csr_count(&corners, ms->corner_face[c]);
    csr_begin(&corners, d->face_count);
    for (uint32_t c = 0; c < d->corner_count; c++)
        if (ms->corner_face[c] != UINT32_MAX)
            csr_place(&corners, ms->corner_face[c], c);
    face_ref *faces = t->faces + ms->first_face;
    for (uint32_t f = 0; f < d->face_count; f++)
        faces[f] = (face_ref){.mesh = mesh_index, .local = f,
                              .first_tri = *next_tri + tris.start[f], .tri_count = tris.start[f + 1] - tris.start[f],
                              .first_corner = *next_corner + corners.start[f],
                              .corner_count = corners.start[f + 1] - corners.start[f]};
    memcpy(t->face_tris + *next_tri, tris.values, (size_t)tris.start[d->face_count] * sizeof *t->face_tris);
    memcpy(t->face_corners + *next_corner, corners.values,
           (size_t)corners.start[d->face_count] * sizeof *t->face_corners);
    *next_tri += tris.start[d->face_count];
    *next_corner += corners.start[d->face_count];
    csr_free(&tris);
    csr_free(&corners);
    return true;
}

/* Global faces with their valid triangles and their corners. */
static bool build_faces(topology *t)
{
    size_t total_tris = 0, total_corners = 0, total_faces = 0;
    for (uint32_t i = 0; i < t->mesh_count; i++) {
        t->meshes[i].first_face = (uint32_t)total_faces;
        total_faces += t->scene_meshes[i].desc.face_count;
        total_tris += t->scene_meshes[i].desc.triangle_count;
        total_corners += t->scene_meshes[i].desc.corner_count;
    }
    /* Faces, triangles and corners of all meshes are indexed with 32 bits (receivers <= corners). */
    if (total_faces >= UINT32_MAX || total_tris >= UINT32_MAX || total_corners >= UINT32_MAX)
        return false;
    t->face_count = (uint32_t)total_faces;
    t->faces = animrad_calloc(t->face_count, sizeof *t->faces);
    t->face_tris = animrad_calloc(total_tris, sizeof *t->face_tris);
    t->face_corners = animrad_calloc(total_corners, sizeof *t->face_corners);
    if (!t->faces || !t->face_tris || !t->face_corners)
        return false;
    uint32_t next_tri = 0, next_corner = 0;
    for (uint32_t i = 0; i < t->mesh_count; i++)
        if (!build_mesh_faces(t, i, &next_tri, &next_corner))
            return false;
    return true;
}

/* Each face's largest reflectance over channels and frames, for the energy bound (§9). */
static bool build_face_reflectance(topology *t)
{
    t->face_rho_max = animrad_calloc(t->face_count, sizeof *t->face_rho_max);
    if (!t->face_rho_max)
        return false;
    for (uint32_t face = 0; face < t->face_count; face++) {
        const mesh *m = &t->scene_meshes[t->faces[face].mesh];
        uint32_t frames = m->desc.reflectance_per_frame ? t->frames : 1;
        double largest = 0;
        for (uint32_t f = 0; f < frames; f++)
            for (int k = 0; k < 3; k++)
                largest = fmax(largest, mesh_reflectance(m, f)[3 * (size_t)t->faces[face].local + k]);
        t->face_rho_max[face] = largest;
    }
    return true;
}

animrad_result topology_build(topology *t, const animrad_scene *scene, uint32_t threads, bool whole_faces,
                              double *seconds_bvh, char *error, size_t error_size)
{
    memset(t, 0, sizeof *t);
    t->scene_meshes = scene->meshes;
    t->frames = scene->frame_count;
    t->mesh_count = scene->mesh_count;
    /* First: receivers' ray offsets depend on the ray tracer's coordinates. */
    double started = animrad_now_seconds();
    animrad_result result =
        visibility_build(scene->meshes, scene->mesh_count, scene->frame_count, threads, &t->vis, error, error_size);
    *seconds_bvh = animrad_now_seconds() - started;
    if (result != ANIMRAD_OK)
        return result;
    /* Scene extent: patches are sized by it, and sun rays must leave the scene. */
    double lo[3], hi[3];
    visibility_bounds(t->vis, lo, hi);
    double diagonal[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    t->scene_diagonal = sqrt(dot3(diagonal, diagonal));
    t->sun_distance = t->scene_diagonal > 0 ? 2 * t->scene_diagonal : 1;
    bool ok = gap_split_build(t, scene->meshes, scene->mesh_count, threads, whole_faces);
    t->meshes = ok ? animrad_calloc(t->mesh_count, sizeof *t->meshes) : NULL;
    ok = t->meshes != NULL;
    for (uint32_t i = 0; ok && i < t->mesh_count; i++)
        ok = build_mesh_areas(&t->scene_meshes[i], t->frames, &t->meshes[i]);
    ok = ok && build_faces(t) && receivers_build(t) && build_face_reflectance(t) && contact_build(t, threads);
    if (ok)
        gap_split_retire(t);
    if (!ok) {
        animrad_format(error, error_size, "out of memory (or more than 2^32 faces, triangles or corners in all "
                                          "meshes) while building receivers and faces");
        topology_free(t);
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    return ANIMRAD_OK;
}

void topology_free(topology *t)
{
    visibility_destroy(t->vis);
    for (uint32_t i = 0; t->meshes && i < t->mesh_count; i++) {
        free(t->meshes[i].corner_receiver);
        free(t->meshes[i].corner_face);
        free(t->meshes[i].corner_area);
        free(t->meshes[i].face_area);
    }
    free(t->meshes);
    gap_split_free(t);
    free(t->faces);
    free(t->face_rho_max);
    free(t->face_open);
    free(t->face_open_row);
    free(t->face_open_frames);
    free(t->face_tris);
    free(t->face_corners);
    free(t->receivers);
    free(t->receiver_corners);
    free(t->receiver_slot_first);
    free(t->receiver_point);
    free(t->receiver_normal);
    free(t->receiver_offset);
    free(t->receiver_static);
    memset(t, 0, sizeof *t);
}
