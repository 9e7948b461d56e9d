/*
 * Receivers (docs/ALGORITHM.md §2, §3): the points where radiance is gathered. The corners of a
 * vertex with one normal share a receiver, so smooth surfaces stay smooth and hard edges stay
 * hard, unless a surface passes through the vertex between their faces. Each receiver sits a
 * little inside its corners' triangles and has a point, normal and ray offset per geo frame.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csr.h"
#include "geometry.h"
#include "solver.h"
#include "util.h"

static bool normals_equal(const float *a, const float *b)
{
    double la = sqrt((double)a[0] * a[0] + (double)a[1] * a[1] + (double)a[2] * a[2]);
    double lb = sqrt((double)b[0] * b[0] + (double)b[1] * b[1] + (double)b[2] * b[2]);
    for (int k = 0; k < 3; k++)
        if (fabs(a[k] / la - b[k] / lb) > NORMAL_TOLERANCE)
            return false;
    return true;
}

/* A point SEPARATED_INSET of the way from a corner's vertex to its face's centroid, lifted off the
 * face by the ray offset, in geo frame geo: where the corner's own side of its vertex is probed. */
static void corner_probe(const topology *t, const mesh *m, const mesh_solver *ms, uint32_t vertex, uint32_t corner,
                         uint32_t geo, float out[3])
{
    const face_ref *fr = &t->faces[ms->first_face + ms->corner_face[corner]];
    double normal[3], centroid[3] = {0, 0, 0}, point[3];
    double area = triangles_normal(m, geo, t->face_tris + fr->first_tri, fr->tri_count, normal);
    for (uint32_t j = 0; j < fr->tri_count && area > 0; j++) {
        double v[9], n[3];
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + j], v);
        double weight = triangle_normal(v, n) / (3 * area);
        for (int a = 0; a < 3; a++)
            centroid[a] += weight * (v[a] + v[3 + a] + v[6 + a]);
    }
    const float *positions = mesh_positions(m, geo);
    for (int a = 0; a < 3; a++) {
        double at = positions[3 * (size_t)vertex + a];
        point[a] = area > 0 ? at + SEPARATED_INSET * (centroid[a] - at) : at;
    }
    double offset = visibility_ray_offset(t->vis, point, area);
    for (int a = 0; a < 3; a++)
        point[a] += offset * normal[a];
    visibility_local_point(t->vis, point, out);
}

/* Scratch of the grouping: a ray query and its frame mask. */
typedef struct grouping {
    visibility_query query;
    uint64_t *frames;
} grouping;

/* For corners of one vertex with the same normal, whether a surface passes through the vertex
 * between the seed corner's face and each candidate's (in any frame): the segment between their
 * probes is blocked. Sharing one receiver there would carry light through a wall that meets the
 * vertex (an object standing in or passing through it) to the faces on its far side. */
static void find_separated(const topology *t, grouping *g, uint32_t mesh_index, uint32_t vertex, uint32_t seed,
                           const uint32_t *candidates, uint32_t count, bool *separated)
{
    const mesh *m = &t->scene_meshes[mesh_index];
    const mesh_solver *ms = &t->meshes[mesh_index];
    visibility_query *q = &g->query;
    float origin[3], targets[VISIBILITY_PACKET][3];
    for (uint32_t k = 0; k < count; k++)
        separated[k] = false;
    for (uint32_t geo = 0; geo < ms->geo_frames; geo++) {
        memset(g->frames, 0, q->mask_words * sizeof *g->frames);
        for (uint32_t f = ms->geo_frames > 1 ? geo : 0; f < (ms->geo_frames > 1 ? geo + 1 : t->frames); f++)
            frame_mask_add(g->frames, f);
        corner_probe(t, m, ms, vertex, seed, geo, origin);
        for (uint32_t k = 0; k < count; k++)
            corner_probe(t, m, ms, vertex, candidates[k], geo, targets[k]);
        visibility_trace(t->vis, q, origin, (const float(*)[3])targets, count, g->frames);
        for (uint32_t k = 0; k < count; k++)
            separated[k] = separated[k] || memcmp(q->masks + (size_t)k * q->mask_words, g->frames,
                                                  q->mask_words * sizeof *g->frames) != 0;
    }
}

/* The corners of each vertex that a valid triangle uses, in corner order. */
static bool vertex_corners(const mesh *m, csr *out)
{
    const animrad_mesh_desc *d = &m->desc;
    uint32_t *corner_vertex = animrad_calloc(d->corner_count, sizeof *corner_vertex);
    if (!corner_vertex || !csr_alloc(out, d->vertex_count, d->corner_count)) {
        free(corner_vertex);
        return false;
    }
    for (uint32_t c = 0; c < d->corner_count; c++)
        corner_vertex[c] = UINT32_MAX;
    for (uint32_t t = 0; t < d->triangle_count; t++)
        for (int k = 0; k < 3 && m->triangle_valid[t]; k++)
            corner_vertex[m->triangle_corners[3 * (size_t)t + k]] = m->triangle_vertices[3 * (size_t)t + k];
    for (uint32_t c = 0; c < d->corner_count; c++)
        if (corner_vertex[c] != UINT32_MAX)
            csr_count(out, corner_vertex[c]);
    csr_begin(out, d->vertex_count);
    for (uint32_t c = 0; c < d->corner_count; c++)
        if (corner_vertex[c] != UINT32_MAX)
            csr_place(out, corner_vertex[c], c);
    free(corner_vertex);
    return true;
}

/* A new receiver of vertex v seeded by corners[0]: it takes every later corner of the vertex with
 * the seed's normal and nothing between their faces, in packets of candidates. Returns whether a
 * surface split any candidate off. */
static bool grow_receiver(topology *t, grouping *g, uint32_t mesh_index, uint32_t v, const uint32_t *corners,
                          uint32_t count, uint32_t *next_corner)
{
    const mesh *m = &t->scene_meshes[mesh_index];
    mesh_solver *ms = &t->meshes[mesh_index];
    const float *normals = mesh_corner_normals(m, 0);
    uint32_t c = corners[0];
    receiver_ref *r = &t->receivers[t->receiver_count];
    *r = (receiver_ref){.mesh = mesh_index, .vertex = v, .first_corner = *next_corner, .corner_count = 1};
    ms->corner_receiver[c] = t->receiver_count;
    t->receiver_corners[(*next_corner)++] = c;
    uint32_t candidates[VISIBILITY_PACKET], candidate_count = 0;
    bool separated[VISIBILITY_PACKET], split = false;
    for (uint32_t k = 1; k <= count; k++) {
        uint32_t other = k < count ? corners[k] : 0;
        if (k < count && ms->corner_receiver[other] == ANIMRAD_NO_RECEIVER &&
            normals_equal(normals + 3 * (size_t)c, normals + 3 * (size_t)other))
            candidates[candidate_count++] = other;
        if (candidate_count == 0 || (candidate_count < VISIBILITY_PACKET && k < count))
            continue;
        find_separated(t, g, mesh_index, v, c, candidates, candidate_count, separated);
        for (uint32_t q = 0; q < candidate_count; q++) {
            split = split || separated[q];
            if (separated[q])
                continue;
            ms->corner_receiver[candidates[q]] = t->receiver_count;
            t->receiver_corners[(*next_corner)++] = candidates[q];
            r->corner_count++;
        }
        candidate_count = 0;
    }
    t->receiver_count++;
    return split;
}

/* Groups the corners of valid triangles by vertex and first-frame normal into receivers, split
 * where a surface passes through the vertex between their faces (find_separated). */
static bool group_receivers(topology *t, grouping *g)
{
    size_t total_corners = 0;
    for (uint32_t i = 0; i < t->mesh_count; i++)
        total_corners += t->scene_meshes[i].desc.corner_count;
    t->receivers = animrad_calloc(total_corners, sizeof *t->receivers); /* at most one per corner */
    t->receiver_corners = animrad_calloc(total_corners, sizeof *t->receiver_corners);
    if (!t->receivers || !t->receiver_corners)
        return false;
    t->receiver_count = 0;
    uint32_t next_corner = 0;
    for (uint32_t i = 0; i < t->mesh_count; i++) {
        const mesh *m = &t->scene_meshes[i];
        mesh_solver *ms = &t->meshes[i];
        ms->first_receiver = t->receiver_count;
        csr corners = {0};
        if (!vertex_corners(m, &corners))
            return false;
        for (uint32_t v = 0; v < m->desc.vertex_count; v++) {
            uint32_t first_of_vertex = t->receiver_count, end = corners.start[v + 1];
            bool split = false;
            for (uint32_t j = corners.start[v]; j < end; j++)
                if (ms->corner_receiver[corners.values[j]] == ANIMRAD_NO_RECEIVER)
                    split = grow_receiver(t, g, i, v, corners.values + j, end - j, &next_corner) || split;
            for (uint32_t r = first_of_vertex; r < t->receiver_count; r++)
                t->receivers[r].separated = split;
        }
        csr_free(&corners);
    }
    return true;
}

/* The point (inset from the vertex towards the area-weighted centroid of its triangles), unit
 * normal and ray offset of receivers first .. last of mesh i in geo frame geo. centroid is scratch
 * of 4 doubles per receiver. */
static void place_receivers(topology *t, uint32_t i, uint32_t geo, uint32_t first, uint32_t last, double *centroid)
{
    const mesh *m = &t->scene_meshes[i];
    const mesh_solver *ms = &t->meshes[i];
    memset(centroid + 4 * (size_t)first, 0, (size_t)(last - first) * 4 * sizeof(double));
    for (uint32_t tri = 0; tri < m->desc.triangle_count; tri++) {
        if (!m->triangle_valid[tri])
            continue;
        double v[9], tn[3];
        triangle_corners_double(m, geo, tri, v);
        double tri_area = triangle_normal(v, tn);
        for (int k = 0; k < 3; k++) {
            double *acc = centroid + 4 * (size_t)ms->corner_receiver[m->triangle_corners[3 * (size_t)tri + k]];
            for (int a = 0; a < 3; a++)
                acc[a] += tri_area * (v[a] + v[3 + a] + v[6 + a]) / 3;
            acc[3] += tri_area;
        }
    }
    const float *positions = mesh_positions(m, geo);
    const float *normals = mesh_corner_normals(m, geo);
    for (uint32_t r = first; r < last; r++) {
        const receiver_ref *rr = &t->receivers[r];
        size_t slot = t->receiver_slot_first[r] + geo;
        double normal[3] = {0, 0, 0}, area = 0;
        for (uint32_t j = 0; j < rr->corner_count; j++) {
            uint32_t c = t->receiver_corners[rr->first_corner + j];
            const float *n = normals + 3 * (size_t)c;
            double n_length = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            for (int a = 0; a < 3; a++)
                normal[a] += n[a] / n_length;
            area += ms->corner_area[(size_t)geo * m->desc.corner_count + c];
        }
        double length = sqrt(dot3(normal, normal));
        if (!(length > 0)) { /* opposite corner normals cancel: take the first one */
            const float *n = normals + 3 * (size_t)t->receiver_corners[rr->first_corner];
            for (int a = 0; a < 3; a++)
                normal[a] = n[a];
            length = sqrt(dot3(normal, normal));
        }
        const double *acc = centroid + 4 * (size_t)r;
        double inset = rr->separated ? SEPARATED_INSET : RECEIVER_INSET;
        double *point = t->receiver_point + 3 * slot;
        for (int a = 0; a < 3; a++) {
            double vertex = positions[3 * (size_t)rr->vertex + a];
            point[a] = vertex + (acc[3] > 0 ? inset * (acc[a] / acc[3] - vertex) : 0);
            t->receiver_normal[3 * slot + a] = normal[a] / length;
        }
        t->receiver_offset[slot] = visibility_ray_offset(t->vis, point, area);
    }
}

/* Receiver geometry in every geo frame of its mesh. */
static bool build_receiver_geometry(topology *t)
{
    t->receiver_slot_first = animrad_calloc(t->receiver_count, sizeof *t->receiver_slot_first);
    t->receiver_static = animrad_calloc(t->receiver_count, sizeof *t->receiver_static);
    if (!t->receiver_slot_first || !t->receiver_static)
        return false;
    size_t slots = 0;
    for (uint32_t r = 0; r < t->receiver_count; r++) {
        t->receiver_slot_first[r] = slots;
        slots += t->meshes[t->receivers[r].mesh].geo_frames;
        t->receiver_static[r] = t->scene_meshes[t->receivers[r].mesh].info.is_static;
    }
    t->receiver_point = animrad_calloc(slots * 3, sizeof(double));
    t->receiver_normal = animrad_calloc(slots * 3, sizeof(double));
    t->receiver_offset = animrad_calloc(slots, sizeof(double));
    /* Area-weighted centroid of the triangles around each receiver: x, y, z, weight. */
    double *centroid = animrad_calloc((size_t)t->receiver_count * 4, sizeof(double));
    bool ok = t->receiver_point && t->receiver_normal && t->receiver_offset && centroid;
    for (uint32_t i = 0; ok && i < t->mesh_count; i++) {
        uint32_t first = t->meshes[i].first_receiver;
        uint32_t last = i + 1 < t->mesh_count ? t->meshes[i + 1].first_receiver : t->receiver_count;
        for (uint32_t geo = 0; geo < t->meshes[i].geo_frames; geo++)
            place_receivers(t, i, geo, first, last, centroid);
    }
    free(centroid);
    return ok;
}

bool receivers_build(topology *t)
{
    grouping g = {0};
    if (visibility_query_init(&g.query, t->frames) != ANIMRAD_OK)
        return false;
    g.frames = animrad_calloc(g.query.mask_words, sizeof *g.frames);
    bool ok = g.frames && group_receivers(t, &g) && build_receiver_geometry(t);
    free(g.frames);
    visibility_query_free(&g.query);
    return ok;
}
