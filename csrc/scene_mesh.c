/*
 * Meshes at the API boundary: every array the caller passes is checked (counts, index ranges,
 * NaN/Inf, negative or out-of-range values) and copied, so the solver can trust its input. Each
 * refusal names the mesh and the first offending element.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "internal.h"
#include "util.h"

/* Checks an array of floats: finite, |v| <= limit, and with nonnegative also >= 0. Names the item
 * and the frame. */
static animrad_result check_floats(animrad_scene *scene, const char *mesh_name, const char *item,
                                   const float *values, size_t items, size_t width, uint32_t frames,
                                   bool nonnegative, float limit)
{
    for (uint32_t f = 0; f < frames; f++) {
        const float *frame_values = values + (size_t)f * items * width;
        for (size_t i = 0; i < items * width; i++) {
            float v = frame_values[i];
            const char *problem = !isfinite(v) ? "a non-finite" : nonnegative && v < 0 ? "a negative"
                                                                 : fabsf(v) > limit    ? "an out-of-range"
                                                                                       : NULL;
            if (problem) {
                char where[32] = "";
                if (frames > 1)
                    snprintf(where, sizeof where, " in frame %u", f);
                animrad_set_error(scene, "mesh '%s': %s %zu has %s value %g%s (limit %g)", mesh_name, item,
                                  i / width, problem, (double)v, where, (double)limit);
                return ANIMRAD_ERROR_INVALID_ARGUMENT;
            }
        }
    }
    return ANIMRAD_OK;
}

/* The element counts of a description's arrays. */
typedef struct mesh_counts {
    size_t positions, normals, reflectance, emission, triangle_indices;
} mesh_counts;

/* The checks that need only the description: sizes, required arrays, every float value. */
static animrad_result check_desc(animrad_scene *scene, const char *name, const animrad_mesh_desc *desc,
                                 mesh_counts *counts)
{
    uint32_t frames = scene->frame_count;
    if (desc->vertex_count == 0 || desc->triangle_count == 0 || desc->corner_count == 0 || desc->face_count == 0) {
        animrad_set_error(scene, "mesh '%s': empty (%u vertices, %u triangles, %u corners, %u faces)", name,
                          desc->vertex_count, desc->triangle_count, desc->corner_count, desc->face_count);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    const char *missing = !desc->triangle_vertices ? "triangle_vertices"
                          : !desc->triangle_corners ? "triangle_corners"
                          : !desc->triangle_faces   ? "triangle_faces"
                          : !desc->positions        ? "positions"
                          : !desc->corner_normals   ? "corner_normals"
                          : !desc->reflectance      ? "reflectance"
                                                    : NULL;
    if (missing) {
        animrad_set_error(scene, "mesh '%s': the required array %s is NULL", name, missing);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (!scene_array_count(desc->vertex_count, 3, desc->positions_per_frame, frames, &counts->positions) ||
        !scene_array_count(desc->corner_count, 3, desc->positions_per_frame, frames, &counts->normals) ||
        !scene_array_count(desc->face_count, 3, desc->reflectance_per_frame, frames, &counts->reflectance) ||
        !scene_array_count(desc->face_count, 3, desc->emission_per_frame, frames, &counts->emission) ||
        !scene_array_count(desc->triangle_count, 3, false, 1, &counts->triangle_indices)) {
        animrad_set_error(scene, "mesh '%s': array sizes overflow", name);
        return ANIMRAD_ERROR_LIMIT;
    }
    uint32_t position_frames = desc->positions_per_frame ? frames : 1;
    animrad_result result = check_floats(scene, name, "vertex", desc->positions, desc->vertex_count, 3,
                                         position_frames, false, ANIMRAD_MAX_COORDINATE);
    if (result == ANIMRAD_OK)
        result = check_floats(scene, name, "corner normal", desc->corner_normals, desc->corner_count, 3,
                              position_frames, false, FLT_MAX);
    if (result == ANIMRAD_OK)
        result = check_floats(scene, name, "face reflectance", desc->reflectance, desc->face_count, 3,
                              desc->reflectance_per_frame ? frames : 1, true, FLT_MAX);
    if (result == ANIMRAD_OK && desc->emission)
        result = check_floats(scene, name, "face emission", desc->emission, desc->face_count, 3,
                              desc->emission_per_frame ? frames : 1, true, ANIMRAD_MAX_RADIANCE);
    return result;
}

/* Copies the description's arrays into m and points m->desc at the copies. */
static animrad_result copy_arrays(animrad_scene *scene, mesh *m, const animrad_mesh_desc *desc,
                                  const mesh_counts *counts)
{
    animrad_result result = ANIMRAD_OK;
    void *copy;
#define COPY(field, source, count, type)                                                     \
    if (result == ANIMRAD_OK) {                                                               \
        result = scene_copy_array(scene, m->name, source, count, sizeof(type), &copy);        \
        m->field = copy;                                                                      \
    }
    COPY(positions, desc->positions, counts->positions, float)
    COPY(corner_normals, desc->corner_normals, counts->normals, float)
    COPY(reflectance, desc->reflectance, counts->reflectance, float)
    COPY(emission, desc->emission, counts->emission, float)
    COPY(triangle_vertices, desc->triangle_vertices, counts->triangle_indices, uint32_t)
    COPY(triangle_corners, desc->triangle_corners, counts->triangle_indices, uint32_t)
    COPY(triangle_faces, desc->triangle_faces, desc->triangle_count, uint32_t)
    COPY(presence, desc->presence, scene->frame_count, uint8_t)
#undef COPY
    if (result != ANIMRAD_OK)
        return result;
    m->desc = *desc;
    m->desc.name = m->name;
    m->desc.positions = m->positions;
    m->desc.corner_normals = m->corner_normals;
    m->desc.reflectance = m->reflectance;
    m->desc.emission = m->emission;
    m->desc.triangle_vertices = m->triangle_vertices;
    m->desc.triangle_corners = m->triangle_corners;
    m->desc.triangle_faces = m->triangle_faces;
    m->desc.presence = m->presence;
    m->desc.positions_per_frame = desc->positions_per_frame != 0;
    m->desc.reflectance_per_frame = desc->reflectance_per_frame != 0;
    m->desc.emission_per_frame = desc->emission_per_frame != 0 && desc->emission;
    m->desc.casts_no_shadows = desc->casts_no_shadows != 0;
    m->desc.shoots_unshadowed = desc->shoots_unshadowed != 0;
    return ANIMRAD_OK;
}

static double triangle_twice_area(const float *positions, const uint32_t *v)
{
    double e1[3], e2[3], c[3];
    vertex_difference(positions, v[1], v[0], e1);
    vertex_difference(positions, v[2], v[0], e2);
    cross3(e1, e2, c);
    double longest = fmax(dot3(e1, e1), dot3(e2, e2));
    double area2 = sqrt(dot3(c, c));
    /* Relative to the edge lengths, so slivers the size of float rounding count as degenerate. */
    return area2 > 1e-10 * longest ? area2 : 0;
}

/* Triangle t's indices are in range and each of its corners has one vertex and one face. */
static animrad_result check_triangle(animrad_scene *scene, const mesh *m, uint32_t t, uint32_t *corner_vertex,
                                     uint32_t *corner_face)
{
    const animrad_mesh_desc *d = &m->desc;
    const uint32_t *tv = m->triangle_vertices + 3 * (size_t)t;
    const uint32_t *tc = m->triangle_corners + 3 * (size_t)t;
    uint32_t face = m->triangle_faces[t];
    if (face >= d->face_count) {
        animrad_set_error(scene, "mesh '%s': triangle %u has face index %u, but the mesh has %u faces", m->name, t,
                          face, d->face_count);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    for (int k = 0; k < 3; k++) {
        if (tv[k] >= d->vertex_count) {
            animrad_set_error(scene, "mesh '%s': triangle %u has vertex index %u, but the mesh has %u vertices",
                              m->name, t, tv[k], d->vertex_count);
            return ANIMRAD_ERROR_INVALID_ARGUMENT;
        }
        if (tc[k] >= d->corner_count) {
            animrad_set_error(scene, "mesh '%s': triangle %u has corner index %u, but the mesh has %u corners",
                              m->name, t, tc[k], d->corner_count);
            return ANIMRAD_ERROR_INVALID_ARGUMENT;
        }
        if ((corner_vertex[tc[k]] != UINT32_MAX && corner_vertex[tc[k]] != tv[k]) ||
            (corner_face[tc[k]] != UINT32_MAX && corner_face[tc[k]] != face)) {
            animrad_set_error(scene, "mesh '%s': corner %u is used with two vertices or faces (triangle %u)", m->name,
                              tc[k], t);
            return ANIMRAD_ERROR_INVALID_ARGUMENT;
        }
        corner_vertex[tc[k]] = tv[k];
        corner_face[tc[k]] = face;
    }
    return ANIMRAD_OK;
}

/* Checks every triangle and marks the degenerate ones (zero area in any frame) invalid, counting
 * them in m->info; counts the corners no triangle uses. corner_vertex is scratch of one entry per
 * corner. */
static animrad_result check_triangles(animrad_scene *scene, mesh *m, uint32_t *corner_vertex,
                                      uint32_t *first_degenerate, uint32_t *unused)
{
    const animrad_mesh_desc *d = &m->desc;
    uint32_t position_frames = d->positions_per_frame ? scene->frame_count : 1;
    uint32_t *corner_face = animrad_calloc(d->corner_count, sizeof *corner_face);
    if (!corner_face) {
        animrad_set_error(scene, "mesh '%s': out of memory", m->name);
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    for (uint32_t c = 0; c < d->corner_count; c++)
        corner_vertex[c] = corner_face[c] = UINT32_MAX;
    animrad_result result = ANIMRAD_OK;
    uint32_t degenerate = 0;
    for (uint32_t t = 0; t < d->triangle_count && result == ANIMRAD_OK; t++) {
        result = check_triangle(scene, m, t, corner_vertex, corner_face);
        const uint32_t *tv = m->triangle_vertices + 3 * (size_t)t;
        bool valid = result == ANIMRAD_OK && tv[0] != tv[1] && tv[1] != tv[2] && tv[0] != tv[2];
        for (uint32_t f = 0; f < position_frames && valid; f++)
            valid = triangle_twice_area(m->positions + (size_t)f * d->vertex_count * 3, tv) > 0;
        m->triangle_valid[t] = valid;
        if (result == ANIMRAD_OK && !valid && degenerate++ == 0)
            *first_degenerate = t;
    }
    free(corner_face);
    *unused = 0;
    for (uint32_t c = 0; c < d->corner_count; c++)
        *unused += corner_vertex[c] == UINT32_MAX;
    m->info.degenerate_triangles = degenerate;
    return result;
}

/* A zero corner normal takes the geometric normal of a triangle using the corner. */
static void replace_zero_normals(animrad_scene *scene, mesh *m)
{
    const animrad_mesh_desc *d = &m->desc;
    uint32_t zero_normals = 0, first_zero = 0;
    for (uint32_t f = 0; f < (d->positions_per_frame ? scene->frame_count : 1); f++) {
        float *normals = m->corner_normals + (size_t)f * d->corner_count * 3;
        const float *positions = m->positions + (size_t)f * d->vertex_count * 3;
        for (uint32_t t = 0; t < d->triangle_count; t++) {
            for (int k = 0; k < 3; k++) {
                float *n = normals + 3 * (size_t)m->triangle_corners[3 * (size_t)t + k];
                double length2 = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
                if (length2 > 1e-24)
                    continue;
                if (zero_normals++ == 0)
                    first_zero = m->triangle_corners[3 * (size_t)t + k];
                const uint32_t *tv = m->triangle_vertices + 3 * (size_t)t;
                double e1[3], e2[3], g[3];
                vertex_difference(positions, tv[1], tv[0], e1);
                vertex_difference(positions, tv[2], tv[0], e2);
                cross3(e1, e2, g);
                double length = sqrt(dot3(g, g));
                for (int a = 0; a < 3; a++) /* unit length: the raw cross product may not fit a float */
                    n[a] = length > 0 ? (float)(g[a] / length) : (a == 2 ? 1.0f : 0.0f);
            }
        }
    }
    if (zero_normals)
        scene_add_warning(scene, "mesh '%s': %u zero corner normals replaced by face normals (first: corner %u)",
                          m->name, zero_normals, first_zero);
}

/* Reflectance at or above ANIMRAD_MAX_REFLECTANCE is clamped to it: convergence needs rho < 1. */
static void clamp_reflectance(animrad_scene *scene, mesh *m)
{
    const animrad_mesh_desc *d = &m->desc;
    size_t values = (size_t)d->face_count * 3 * (d->reflectance_per_frame ? scene->frame_count : 1);
    uint32_t clamped = 0;
    size_t first_clamped = 0;
    for (size_t i = 0; i < values; i++) {
        if (m->reflectance[i] >= ANIMRAD_MAX_REFLECTANCE) {
            if (clamped++ == 0)
                first_clamped = (i / 3) % d->face_count;
            m->reflectance[i] = ANIMRAD_MAX_REFLECTANCE;
        }
    }
    if (clamped)
        scene_add_warning(scene, "mesh '%s': %u reflectance values at or above %g clamped (first: face %zu)",
                          m->name, clamped, (double)ANIMRAD_MAX_REFLECTANCE, first_clamped);
    m->info.clamped_reflectances = clamped;
}

/* The validation that needs the copied arrays: topology, degenerate triangles, normals, clamping.
 * Fills m->triangle_valid and m->info; adds warnings only when the mesh is accepted. */
static animrad_result validate_mesh(animrad_scene *scene, mesh *m)
{
    uint32_t *corner_vertex = animrad_calloc(m->desc.corner_count, sizeof *corner_vertex);
    m->triangle_valid = animrad_calloc(m->desc.triangle_count, 1);
    if (!corner_vertex || !m->triangle_valid) {
        free(corner_vertex);
        animrad_set_error(scene, "mesh '%s': out of memory", m->name);
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    uint32_t first_degenerate = 0, unused = 0;
    animrad_result result = check_triangles(scene, m, corner_vertex, &first_degenerate, &unused);
    free(corner_vertex);
    if (result != ANIMRAD_OK)
        return result;
    replace_zero_normals(scene, m);
    if (m->info.degenerate_triangles)
        scene_add_warning(scene, "mesh '%s': %u degenerate triangles kept out of the solve (first: triangle %u)",
                          m->name, m->info.degenerate_triangles, first_degenerate);
    if (unused)
        scene_add_warning(scene, "mesh '%s': %u corners are used by no triangle and read 0", m->name, unused);
    clamp_reflectance(scene, m);
    m->info.is_static = !m->desc.positions_per_frame && m->presence == NULL;
    return ANIMRAD_OK;
}

animrad_result animrad_scene_add_mesh(animrad_scene *scene, const animrad_mesh_desc *desc, uint32_t *out_mesh_index)
{
    mesh m;
    memset(&m, 0, sizeof m);
    animrad_result result = scene_begin_add(scene, desc != NULL, "mesh", "meshes", desc ? desc->name : NULL,
                                            scene ? scene->mesh_count : 0, &m.name);
    if (result != ANIMRAD_OK)
        return result;
    mesh_counts counts;
    result = check_desc(scene, m.name, desc, &counts);
    if (result == ANIMRAD_OK)
        result = copy_arrays(scene, &m, desc, &counts);
    if (result == ANIMRAD_OK)
        result = validate_mesh(scene, &m);
    if (result == ANIMRAD_OK &&
        !scene_reserve((void **)&scene->meshes, &scene->mesh_capacity, scene->mesh_count, sizeof *scene->meshes)) {
        animrad_set_error(scene, "mesh '%s': out of memory", m.name);
        result = ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    if (result != ANIMRAD_OK) {
        scene_mesh_free(&m);
        return result;
    }
    if (out_mesh_index)
        *out_mesh_index = scene->mesh_count;
    scene->meshes[scene->mesh_count++] = m;
    return ANIMRAD_OK;
}

animrad_result animrad_scene_get_mesh(const animrad_scene *scene, uint32_t mesh_index, animrad_mesh_desc *out_mesh)
{
    if (!scene || !out_mesh || mesh_index >= scene->mesh_count)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    *out_mesh = scene->meshes[mesh_index].desc;
    return ANIMRAD_OK;
}

animrad_result animrad_scene_get_mesh_info(const animrad_scene *scene, uint32_t mesh_index, animrad_mesh_info *out_info)
{
    if (!scene || !out_info || mesh_index >= scene->mesh_count)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    *out_info = scene->meshes[mesh_index].info;
    return ANIMRAD_OK;
}
