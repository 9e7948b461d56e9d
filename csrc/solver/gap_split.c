/*
 * Faces split where a surface hangs just off them (docs/ALGORITHM.md §9b).
 *
 * A face is one element: it sends what it reflects evenly from its whole area (§9). Where a
 * surface hangs a little off part of it, what falls on that part and on the rest differs sharply
 * within the face: a ceiling face half over a lamp 2 cm under it is lit by the lamp's back on one
 * half and, as one element, sends that light out of its other half into the room, where Cycles
 * keeps most of it in the gap. Such a face is replaced, for the solve, by a grid of sub-triangles
 * about as fine as the gap (the element mesh refined at a discontinuity of the light, as in
 * Heckbert 1992 and Lischinski, Tampieri & Greenberg 1992, on a regular grid rather than along the
 * outline): the sub-triangles are the faces of an internal mesh with the face's reflectance and
 * interpolated shading normals, and take, send and receive light as every face does. The face
 * keeps its corners' receivers (the results the user gets) and its place in the ray tracing
 * scenes, but takes and sends no light (its open share is 0).
 *
 * A face is split when its probes (§9a's points, along each triangle's normal, in the static
 * scene) meet, for some points, a surface farther than the contact gap and nearer than GAP_SPLIT
 * times the face's size, and for others none that near. Only faces of static meshes that emit
 * nothing are split: a moving face's gap changes with the frame, and an emitter's sub-faces would
 * emit twice with it.
 */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "solver.h"

#define PROBES (CONTACT_SPLIT * CONTACT_SPLIT)

static bool face_emits(const mesh *m, uint32_t frames, uint32_t face)
{
    if (!m->emission)
        return false;
    for (uint32_t f = 0; f < (m->desc.emission_per_frame ? frames : 1); f++)
        for (int k = 0; k < 3; k++)
            if (mesh_emission(m, f)[3 * (size_t)face + k] != 0)
                return true;
    return false;
}

/* A face to split: into rows rows of sub-triangles a triangle, for a gap of `gap` times its size. */
typedef struct split_candidate {
    uint32_t mesh, face, rows;
    double gap;
} split_candidate;

/* The rows of sub-triangles each triangle of a face (its count valid triangles tris) is split into,
 * or 0 when the face stays whole; *gap is the nearest gap over the face's size. */
static uint32_t split_rows(const topology *t, const mesh *m, const uint32_t *tris, uint32_t count, double *gap)
{
    double area = 0, v[9], normal[3];
    for (uint32_t j = 0; j < count; j++) {
        triangle_corners_double(m, 0, tris[j], v);
        area += triangle_normal(v, normal);
    }
    if (!(area > 0))
        return 0;
    double size = sqrt(area), contact = CONTACT_GAP * size, reach = GAP_SPLIT * size, nearest = INFINITY;
    bool open = false;
    for (uint32_t j = 0; j < count; j++) {
        double points[PROBES][3];
        float origins[PROBES][3];
        visibility_hit hits[PROBES];
        triangle_corners_double(m, 0, tris[j], v);
        triangle_normal(v, normal);
        midpoint_points(v, CONTACT_SPLIT, points);
        probe_origins(t, points, normal, area, origins);
        float direction[3] = {(float)normal[0], (float)normal[1], (float)normal[2]};
        visibility_first_hits(t->vis, VISIBILITY_STATIC, (const float(*)[3])origins, direction, PROBES, hits);
        for (int k = 0; k < PROBES; k++) {
            if (!hits[k].found || hits[k].distance > reach)
                open = true;
            else if (hits[k].distance > contact)
                nearest = fmin(nearest, hits[k].distance);
        }
    }
    if (!open || isinf(nearest))
        return 0;
    *gap = nearest / size;
    double rows = ceil(size / nearest);
    return rows < 2 ? 2 : rows > GAP_SPLIT_MAX ? GAP_SPLIT_MAX : (uint32_t)rows;
}

/* Grid point (a, b) of a triangle split into `rows` rows: barycentric weights w = ((rows - a - b),
 * a, b) / rows of its vertices p. A point on an edge is placed from the edge's two ends alone, in
 * the order of their positions, so the triangles on either side of the edge place it bitwise
 * alike and the sub-faces share it. */
static void grid_point(const float *p[3], uint32_t rows, uint32_t a, uint32_t b, double w[3], float out[3])
{
    w[0] = (double)(rows - a - b) / rows;
    w[1] = (double)a / rows;
    w[2] = (double)b / rows;
    for (int i = 0; i < 3; i++)
        if (w[i] == 1) {
            memcpy(out, p[i], 3 * sizeof *out);
            return;
        }
    for (int i = 0; i < 3; i++)
        if (w[i] == 0) {
            const float *x = p[(i + 1) % 3], *y = p[(i + 2) % 3];
            double along = w[(i + 2) % 3];
            if (memcmp(x, y, 3 * sizeof *x) > 0) {
                const float *swap = x;
                x = y;
                y = swap;
                along = w[(i + 1) % 3];
            }
            for (int k = 0; k < 3; k++)
                out[k] = (float)(x[k] + ((double)y[k] - x[k]) * along);
            return;
        }
    for (int k = 0; k < 3; k++)
        out[k] = (float)(w[0] * p[0][k] + w[1] * p[1][k] + w[2] * p[2][k]);
}

static uint32_t grid_index(uint32_t rows, uint32_t a, uint32_t b)
{
    return a * (rows + 1) - a * (a - 1) / 2 + b;
}

/* Appends triangle tri of parent split into `rows` rows to m: its grid points at *points on, its
 * sub-triangles (each a face with the parent face's reflectance, wound as the parent) at *subs
 * on, their corners' normals interpolated from the parent's corners. */
static void split_triangle(const mesh *parent, uint32_t tri, uint32_t rows, uint32_t frames, mesh *m,
                           uint32_t *points, uint32_t *subs)
{
    const float *p[3], *n[3];
    for (int k = 0; k < 3; k++) {
        p[k] = parent->positions + 3 * (size_t)parent->triangle_vertices[3 * (size_t)tri + k];
        n[k] = parent->corner_normals + 3 * (size_t)parent->triangle_corners[3 * (size_t)tri + k];
    }
    double v[9], geometric[3];
    triangle_corners_double(parent, 0, tri, v);
    triangle_normal(v, geometric);
    uint32_t first = *points, face = parent->triangle_faces[tri];
    double weights[(GAP_SPLIT_MAX + 1) * (GAP_SPLIT_MAX + 2) / 2][3];
    for (uint32_t a = 0; a <= rows; a++)
        for (uint32_t b = 0; a + b <= rows; b++)
            grid_point(p, rows, a, b, weights[grid_index(rows, a, b)],
                       m->positions + 3 * (size_t)(first + grid_index(rows, a, b)));
    *points += (rows + 1) * (rows + 2) / 2;
    size_t reflectance_frames = parent->desc.reflectance_per_frame ? frames : 1;
    for (uint32_t a = 0; a < rows; a++)
        for (uint32_t b = 0; a + b < rows; b++)
            for (int down = 0; down < (a + b + 1 < rows ? 2 : 1); down++) {
                /* (a, b), (a + 1, b), (a, b + 1) and, below the diagonal, (a + 1, b), (a + 1, b + 1), (a, b + 1). */
                uint32_t grid[3] = {grid_index(rows, a + (uint32_t)down, b), grid_index(rows, a + 1, b + (uint32_t)down),
                                    grid_index(rows, a, b + 1)};
                uint32_t s = (*subs)++;
                for (int k = 0; k < 3; k++) {
                    const double *w = weights[grid[k]];
                    double normal[3], length = 0;
                    for (int c = 0; c < 3; c++) {
                        normal[c] = w[0] * n[0][c] + w[1] * n[1][c] + w[2] * n[2][c];
                        length += normal[c] * normal[c];
                    }
                    length = sqrt(length);
                    for (int c = 0; c < 3; c++)
                        m->corner_normals[9 * (size_t)s + 3 * k + c] =
                            (float)(length > 0 ? normal[c] / length : geometric[c]);
                    m->triangle_vertices[3 * (size_t)s + k] = first + grid[k];
                    m->triangle_corners[3 * (size_t)s + k] = 3 * s + (uint32_t)k;
                }
                m->triangle_faces[s] = s;
                for (size_t f = 0; f < reflectance_frames; f++)
                    memcpy(m->reflectance + (f * m->desc.face_count + s) * 3,
                           mesh_reflectance(parent, (uint32_t)f) + 3 * (size_t)face, 3 * sizeof(float));
            }
}

/* Merges grid points at bitwise the same position (the edges two split triangles share). */
static bool weld_points(mesh *m)
{
    uint32_t *weld = welded_vertices(m), *index = malloc(m->desc.vertex_count * sizeof *index);
    if (!weld || !index) {
        free(weld);
        free(index);
        return false;
    }
    uint32_t kept = 0;
    for (uint32_t k = 0; k < m->desc.vertex_count; k++) {
        if (weld[k] == k) {
            memmove(m->positions + 3 * (size_t)kept, m->positions + 3 * (size_t)k, 3 * sizeof *m->positions);
            index[k] = kept++;
        }
    }
    for (size_t c = 0; c < 3 * (size_t)m->desc.triangle_count; c++)
        m->triangle_vertices[c] = index[weld[m->triangle_vertices[c]]];
    m->desc.vertex_count = kept;
    free(weld);
    free(index);
    return true;
}

/* The split mesh of parent's faces with rows[face] > 0 (their valid triangles in tris). */
static bool build_split_mesh(const mesh *parent, const csr *tris, const uint32_t *rows, uint32_t frames, mesh *m)
{
    size_t points = 0, subs = 0;
    for (uint32_t f = 0; f < parent->desc.face_count; f++) {
        size_t r = rows[f], count = r > 0 ? tris->start[f + 1] - tris->start[f] : 0;
        points += count * (r + 1) * (r + 2) / 2;
        subs += count * r * r;
    }
    if (points >= UINT32_MAX || 3 * subs >= UINT32_MAX)
        return false;
    memset(m, 0, sizeof *m);
    animrad_mesh_desc *d = &m->desc;
    size_t reflectance_frames = parent->desc.reflectance_per_frame ? frames : 1;
    char name[300];
    snprintf(name, sizeof name, "%s (split)", parent->name);
    m->name = scene_copy_name(name, "split mesh", 0);
    m->positions = malloc(points * 3 * sizeof *m->positions);
    m->corner_normals = malloc(subs * 9 * sizeof *m->corner_normals);
    m->reflectance = malloc(reflectance_frames * subs * 3 * sizeof *m->reflectance);
    m->triangle_vertices = malloc(subs * 3 * sizeof *m->triangle_vertices);
    m->triangle_corners = malloc(subs * 3 * sizeof *m->triangle_corners);
    m->triangle_faces = malloc(subs * sizeof *m->triangle_faces);
    m->triangle_valid = malloc(subs);
    if (!m->name || !m->positions || !m->corner_normals || !m->reflectance || !m->triangle_vertices ||
        !m->triangle_corners || !m->triangle_faces || !m->triangle_valid)
        return false;
    *d = (animrad_mesh_desc){.name = m->name, .vertex_count = (uint32_t)points, .triangle_count = (uint32_t)subs,
                             .corner_count = 3 * (uint32_t)subs, .face_count = (uint32_t)subs,
                             .triangle_vertices = m->triangle_vertices, .triangle_corners = m->triangle_corners,
                             .triangle_faces = m->triangle_faces, .positions = m->positions,
                             .corner_normals = m->corner_normals, .reflectance = m->reflectance,
                             .reflectance_per_frame = parent->desc.reflectance_per_frame,
                             .casts_no_shadows = parent->desc.casts_no_shadows,
                             .shoots_unshadowed = parent->desc.shoots_unshadowed};
    uint32_t next_point = 0, next_sub = 0;
    for (uint32_t f = 0; f < parent->desc.face_count; f++)
        for (uint32_t j = tris->start[f]; rows[f] > 0 && j < tris->start[f + 1]; j++)
            split_triangle(parent, tris->values[j], rows[f], frames, m, &next_point, &next_sub);
    if (!weld_points(m))
        return false;
    d->positions = m->positions;
    m->info.is_static = 1;
    for (uint32_t s = 0; s < d->triangle_count; s++) {
        double v[9], normal[3];
        triangle_corners_double(m, 0, s, v);
        m->triangle_valid[s] = triangle_normal(v, normal) > 0;
        m->info.degenerate_triangles += !m->triangle_valid[s];
    }
    return true;
}

static int compare_candidates(const void *a, const void *b)
{
    const split_candidate *x = a, *y = b;
    if (x->gap != y->gap)
        return x->gap < y->gap ? -1 : 1;
    if (x->mesh != y->mesh)
        return x->mesh < y->mesh ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

/* A static mesh's valid triangles by face, and its faces to split appended to *candidates (room
 * for every face). */
static bool mesh_candidates(const topology *t, uint32_t mesh_index, uint32_t threads, csr *tris,
                            split_candidate *candidates, size_t *count)
{
    const mesh *m = &t->scene_meshes[mesh_index];
    const animrad_mesh_desc *d = &m->desc;
    if (!mesh_face_triangles(m, tris))
        return false;
    split_candidate *own = candidates + *count;
    uint32_t team = threads ? threads : (uint32_t)omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(team) if (d->face_count >= PARALLEL_MINIMUM)
    for (uint32_t f = 0; f < d->face_count; f++) {
        own[f] = (split_candidate){.mesh = mesh_index, .face = f, .gap = INFINITY};
        if (!face_emits(m, t->frames, f))
            own[f].rows = split_rows(t, m, tris->values + tris->start[f], tris->start[f + 1] - tris->start[f], &own[f].gap);
    }
    size_t kept = 0;
    for (uint32_t f = 0; f < d->face_count; f++)
        if (own[f].rows > 0)
            own[kept++] = own[f];
    *count += kept;
    return true;
}

/* Picks the faces to split, the narrowest gaps first, while their sub-triangles stay within
 * GAP_SPLIT_SHARE of the scene's triangles: rows[mesh][face], and their ids in t->split_faces (in
 * mesh and face order). */
static bool pick_faces(topology *t, const csr *tris, split_candidate *candidates, size_t count, uint32_t **rows)
{
    uint64_t triangles = 0, used = 0;
    for (uint32_t i = 0; i < t->user_mesh_count; i++)
        triangles += t->scene_meshes[i].desc.triangle_count;
    uint64_t budget = (uint64_t)(GAP_SPLIT_SHARE * (double)triangles);
    qsort(candidates, count, sizeof *candidates, compare_candidates);
    uint32_t picked = 0;
    for (size_t k = 0; k < count; k++) {
        const split_candidate *c = &candidates[k];
        uint64_t cost = (uint64_t)(tris[c->mesh].start[c->face + 1] - tris[c->mesh].start[c->face]) * c->rows * c->rows;
        if (used + cost > budget)
            continue;
        used += cost;
        rows[c->mesh][c->face] = c->rows;
        picked++;
    }
    t->split_faces = malloc((picked ? picked : 1) * sizeof *t->split_faces);
    if (!t->split_faces)
        return false;
    for (uint32_t i = 0; i < t->user_mesh_count; i++)
        for (uint32_t f = 0; rows[i] && f < t->scene_meshes[i].desc.face_count; f++)
            if (rows[i][f] > 0)
                t->split_faces[t->split_face_count++] = animrad_face_id(i, f);
    return true;
}

bool gap_split_build(topology *t, const mesh *meshes, uint32_t mesh_count, uint32_t threads, bool whole_faces)
{
    t->user_mesh_count = t->mesh_count = mesh_count;
    t->whole_faces = whole_faces;
    t->mesh_list = malloc((2 * (size_t)mesh_count + 1) * sizeof *t->mesh_list); /* room for one split mesh each */
    if (!t->mesh_list)
        return false;
    memcpy(t->mesh_list, meshes, mesh_count * sizeof *meshes);
    t->scene_meshes = t->mesh_list;
    if (whole_faces)
        return true;
    size_t faces = 0, count = 0;
    for (uint32_t i = 0; i < mesh_count; i++)
        faces += meshes[i].info.is_static ? meshes[i].desc.face_count : 0;
    csr *tris = calloc(mesh_count ? mesh_count : 1, sizeof *tris);
    uint32_t **rows = calloc(mesh_count ? mesh_count : 1, sizeof *rows);
    split_candidate *candidates = malloc((faces ? faces : 1) * sizeof *candidates);
    bool ok = tris && rows && candidates;
    for (uint32_t i = 0; ok && i < mesh_count; i++) {
        if (!meshes[i].info.is_static)
            continue;
        rows[i] = calloc(meshes[i].desc.face_count ? meshes[i].desc.face_count : 1, sizeof *rows[i]);
        ok = rows[i] && mesh_candidates(t, i, threads, &tris[i], candidates, &count);
    }
    ok = ok && pick_faces(t, tris, candidates, count, rows);
    for (uint32_t i = 0; ok && i < mesh_count; i++) {
        bool any = false;
        for (uint32_t f = 0; rows[i] && f < meshes[i].desc.face_count && !any; f++)
            any = rows[i][f] > 0;
        if (!any)
            continue;
        mesh *sub = &t->mesh_list[t->mesh_count];
        ok = build_split_mesh(&meshes[i], &tris[i], rows[i], t->frames, sub);
        if (ok)
            t->mesh_count++;
        else
            scene_mesh_free(sub);
    }
    for (uint32_t i = 0; tris && rows && i < mesh_count; i++) {
        csr_free(&tris[i]);
        free(rows[i]);
    }
    free(tris);
    free(rows);
    free(candidates);
    return ok;
}

void gap_split_retire(topology *t)
{
    for (uint32_t i = 0; i < t->split_face_count; i++) {
        uint32_t face = t->meshes[t->split_faces[i] >> 32].first_face + (uint32_t)t->split_faces[i];
        t->face_open[face] = 0;
        uint32_t row = t->face_open_row[face];
        for (uint32_t f = 0; row != ANIMRAD_NO_ROW && f < t->frames; f++)
            t->face_open_frames[(size_t)row * t->frames + f] = 0;
    }
}

void gap_split_free(topology *t)
{
    for (uint32_t i = t->user_mesh_count; t->mesh_list && i < t->mesh_count; i++)
        scene_mesh_free(&t->mesh_list[i]);
    free(t->mesh_list);
    free(t->split_faces);
}
