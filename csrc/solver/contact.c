/*
 * What rests on a face (docs/ALGORITHM.md §9a): the share of each face that no light can reach or
 * leave because something stands on it, is sunk into it or lies a hair above it. A floor face half
 * under a box takes its light through its open half only, and sends all it reflects from there;
 * counted as one element of its whole area it would send half of it into the box, where nothing
 * comes out. So a face's unshot power and the radiance it gains count its open area alone.
 *
 * A point of a face is covered when the ray from it along the face's normal first meets the back
 * of a closed mesh (the point is inside a solid) or any surface closer than CONTACT_GAP times the
 * square root of the face's area (a gap far thinner than the face, which light reaches only from
 * its edge). A static face is measured once against the static meshes, and again in each frame in
 * which moving meshes come near it; a moving face in every frame. The open share is stored per
 * frame only for those faces.
 */
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "solver.h"

#define CONTACT_POINTS (CONTACT_SPLIT * CONTACT_SPLIT)
_Static_assert(CONTACT_POINTS <= VISIBILITY_PACKET, "a triangle's probes are one packet");

static int compare_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

typedef struct placed_vertex {
    float position[3];
    uint32_t index;
} placed_vertex;

static int compare_placed(const void *a, const void *b)
{
    const placed_vertex *x = a, *y = b;
    int order = memcmp(x->position, y->position, sizeof x->position);
    return order ? order : (x->index > y->index) - (x->index < y->index);
}

uint32_t *welded_vertices(const mesh *m)
{
    uint32_t count = m->desc.vertex_count;
    placed_vertex *placed = malloc((count ? count : 1) * sizeof *placed);
    uint32_t *weld = malloc((count ? count : 1) * sizeof *weld);
    if (!placed || !weld) {
        free(placed);
        free(weld);
        return NULL;
    }
    for (uint32_t k = 0; k < count; k++) {
        memcpy(placed[k].position, m->positions + 3 * (size_t)k, sizeof placed[k].position);
        placed[k].index = k;
    }
    qsort(placed, count, sizeof *placed, compare_placed);
    for (uint32_t k = 0; k < count; k++) {
        bool same = k > 0 && memcmp(placed[k - 1].position, placed[k].position, sizeof placed[k].position) == 0;
        weld[placed[k].index] = same ? weld[placed[k - 1].index] : placed[k].index;
    }
    free(placed);
    return weld;
}

/* Whether mesh m's valid triangles close a surface: every edge (between welded vertices) is used
 * exactly once in each direction, so the mesh has an inside. *ok is cleared when out of memory. */
static bool mesh_closed(const mesh *m, bool *ok)
{
    size_t count = 0;
    for (uint32_t t = 0; t < m->desc.triangle_count; t++)
        count += m->triangle_valid[t] ? 3 : 0;
    if (count == 0)
        return false;
    uint32_t *weld = welded_vertices(m);
    uint64_t *edges = malloc(count * sizeof *edges);
    if (!weld || !edges) {
        free(weld);
        free(edges);
        *ok = false;
        return false;
    }
    size_t next = 0;
    for (uint32_t t = 0; t < m->desc.triangle_count; t++) {
        if (!m->triangle_valid[t])
            continue;
        const uint32_t *v = m->triangle_vertices + 3 * (size_t)t;
        for (int k = 0; k < 3; k++)
            edges[next++] = (uint64_t)weld[v[k]] << 32 | weld[v[(k + 1) % 3]];
    }
    qsort(edges, count, sizeof *edges, compare_u64);
    bool closed = true;
    for (size_t i = 0; i < count && closed; i++) {
        uint64_t reverse = edges[i] << 32 | edges[i] >> 32;
        closed = (i + 1 == count || edges[i + 1] != edges[i]) &&
                 bsearch(&reverse, edges, count, sizeof *edges, compare_u64) != NULL;
    }
    free(weld);
    free(edges);
    return closed;
}

/* A probe looks at this many surfaces at most (beyond: open). */
#define CONTACT_MAX_HITS 64

/* Whether a probe from origin along direction whose first surface in one scene (the static one, or
 * a frame's moving meshes) is `first` is covered there: that surface is nearer than gap, or it is
 * the back of a closed mesh that the probe starts inside: along the probe it meets that mesh's
 * surfaces from the back once more than from the front (its winding number; a closed room, whose
 * faces point in, counts -1 inside and 0 outside, and its outer side is the back). Only then is
 * the rest of the probe traced. */
static bool probe_covered(const topology *t, const bool *closed, uint32_t scene, const float origin[3],
                          const float direction[3], double gap, const visibility_hit *first)
{
    if (!first->found)
        return false;
    if (first->distance <= gap)
        return true;
    if (!closed[first->mesh] || !first->back)
        return false;
    int winding = 1;
    float distance = first->distance;
    for (uint32_t hit = 1; hit < CONTACT_MAX_HITS; hit++) {
        /* Past this surface (a ray through a shared edge meets its triangles once). */
        float after = distance + 4 * FLT_EPSILON * fmaxf(1.0f, distance);
        uint32_t mesh_index;
        bool back;
        if (!visibility_next_hit(t->vis, scene, origin, direction, after, &mesh_index, &distance, &back))
            return winding > 0;
        if (mesh_index == first->mesh)
            winding += back ? 1 : -1;
    }
    return false; /* too many surfaces to tell: open */
}

void probe_origins(const topology *t, double (*points)[3], const double normal[3], double face_area,
                          float (*origins)[3])
{
    for (int k = 0; k < CONTACT_POINTS; k++) {
        double offset = visibility_ray_offset(t->vis, points[k], face_area), start[3];
        for (int a = 0; a < 3; a++)
            start[a] = points[k][a] + offset * normal[a];
        visibility_local_point(t->vis, start, origins[k]);
    }
}

static bool within(const double p[3], const double lo[3], const double hi[3], double grow)
{
    for (int a = 0; a < 3; a++)
        if (p[a] < lo[a] - grow || p[a] > hi[a] + grow)
            return false;
    return true;
}

/* Whether the mesh's faces may move between frames (then their open share is measured per frame). */
static bool mesh_moves(const topology *t, uint32_t mesh_index)
{
    return t->meshes[mesh_index].geo_frames > 1 || !t->scene_meshes[mesh_index].info.is_static;
}

/* The open share of face in one frame: each point's verdict in the static scene (kept in
 * static_covered across frames when given: 2 for not known yet), or'ed with its verdict in frame's
 * scene of moving meshes when with_moving and the point is within the gap of their box (only there
 * can they cover it). */
static double face_open_in(const topology *t, const bool *closed, uint32_t face, uint32_t frame, bool with_moving,
                           uint8_t *static_covered)
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    uint32_t geo = t->meshes[fr->mesh].geo_frames > 1 ? frame : 0;
    double whole = face_area(t, face, frame), open = 0, v[9], normal[3];
    if (!(whole > 0))
        return 1;
    double gap = CONTACT_GAP * sqrt(whole), lo[3], hi[3];
    bool any_covered = false;
    with_moving = with_moving && visibility_frame_box(t->vis, frame, lo, hi);
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        double points[CONTACT_POINTS][3];
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        double area = triangle_normal(v, normal);
        midpoint_points(v, CONTACT_SPLIT, points);
        float direction[3] = {(float)normal[0], (float)normal[1], (float)normal[2]}, origins[CONTACT_POINTS][3];
        bool have_origins = false, covered[CONTACT_POINTS];
        uint8_t *known = static_covered ? static_covered + (size_t)i * CONTACT_POINTS : NULL;
        visibility_hit hits[CONTACT_POINTS];
        if (known && known[0] != 2) {
            for (int k = 0; k < CONTACT_POINTS; k++)
                covered[k] = known[k];
        } else {
            probe_origins(t, points, normal, whole, origins);
            have_origins = true;
            visibility_first_hits(t->vis, VISIBILITY_STATIC, (const float(*)[3])origins, direction, CONTACT_POINTS, hits);
            for (int k = 0; k < CONTACT_POINTS; k++) {
                covered[k] = probe_covered(t, closed, VISIBILITY_STATIC, origins[k], direction, gap, &hits[k]);
                if (known)
                    known[k] = covered[k];
            }
        }
        bool near = false;
        for (int k = 0; k < CONTACT_POINTS && with_moving; k++)
            near |= !covered[k] && within(points[k], lo, hi, gap);
        if (near) {
            if (!have_origins)
                probe_origins(t, points, normal, whole, origins);
            visibility_first_hits(t->vis, frame, (const float(*)[3])origins, direction, CONTACT_POINTS, hits);
            for (int k = 0; k < CONTACT_POINTS; k++)
                covered[k] = covered[k] || probe_covered(t, closed, frame, origins[k], direction, gap, &hits[k]);
        }
        for (int k = 0; k < CONTACT_POINTS; k++) {
            open += covered[k] ? 0 : area / CONTACT_POINTS;
            any_covered |= covered[k];
        }
    }
    /* Exactly 1 when nothing covers it, so a scene without contacts solves bitwise as before. */
    return any_covered ? fmin(1.0, open / whole) : 1;
}

/* A static face's box grown by its gap: only moving meshes whose box comes into it can cover it. */
typedef struct face_reach {
    double lo[3], hi[3];
} face_reach;

static face_reach face_reach_of(const topology *t, uint32_t face)
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    double gap = CONTACT_GAP * sqrt(face_area(t, face, 0)), v[9];
    face_reach reach;
    for (int a = 0; a < 3; a++) {
        reach.lo[a] = INFINITY;
        reach.hi[a] = -INFINITY;
    }
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, 0, t->face_tris[fr->first_tri + i], v);
        for (int k = 0; k < 9; k++) {
            reach.lo[k % 3] = fmin(reach.lo[k % 3], v[k] - gap);
            reach.hi[k % 3] = fmax(reach.hi[k % 3], v[k] + gap);
        }
    }
    return reach;
}

/* Whether frame's moving meshes (VISIBILITY_STATIC: any frame's) come into a face's reach. */
static bool moving_near(const topology *t, const face_reach *reach, uint32_t frame)
{
    double lo[3], hi[3];
    if (!visibility_frame_box(t->vis, frame, lo, hi))
        return false;
    for (int a = 0; a < 3; a++)
        if (reach->hi[a] < lo[a] || reach->lo[a] > hi[a])
            return false;
    return true;
}

/* Whether face's open share may differ between frames: its mesh moves, or moving meshes come near. */
static bool open_varies(const topology *t, uint32_t face)
{
    if (mesh_moves(t, t->faces[face].mesh))
        return true;
    face_reach reach = face_reach_of(t, face);
    if (!moving_near(t, &reach, VISIBILITY_STATIC))
        return false;
    for (uint32_t f = 0; f < t->frames; f++)
        if (moving_near(t, &reach, f))
            return true;
    return false;
}

static void face_open_build(topology *t, const bool *closed, uint32_t face, uint8_t *static_covered)
{
    const face_ref *fr = &t->faces[face];
    uint32_t row = t->face_open_row[face];
    if (row == ANIMRAD_NO_ROW) {
        t->face_open[face] = face_open_in(t, closed, face, 0, false, NULL);
        return;
    }
    bool moves = mesh_moves(t, fr->mesh);
    face_reach reach = moves ? (face_reach){.lo = {0}, .hi = {0}} : face_reach_of(t, face);
    for (uint32_t k = 0; k < fr->tri_count * CONTACT_POINTS; k++)
        static_covered[k] = 2; /* not known yet */
    for (uint32_t f = 0; f < t->frames; f++)
        t->face_open_frames[(size_t)row * t->frames + f] =
            face_open_in(t, closed, face, f, moves || moving_near(t, &reach, f), moves ? NULL : static_covered);
    t->face_open[face] = t->face_open_frames[(size_t)row * t->frames];
}

bool contact_build(topology *t, uint32_t threads)
{
    t->face_open = animrad_calloc(t->face_count ? t->face_count : 1, sizeof *t->face_open);
    t->face_open_row = animrad_calloc(t->face_count ? t->face_count : 1, sizeof *t->face_open_row);
    bool *closed = animrad_calloc(t->mesh_count ? t->mesh_count : 1, sizeof *closed);
    bool ok = t->face_open && t->face_open_row && closed;
    uint32_t largest_face = 0;
    for (uint32_t i = 0; ok && i < t->mesh_count; i++)
        closed[i] = mesh_closed(&t->scene_meshes[i], &ok);
    uint32_t rows = 0;
    for (uint32_t face = 0; ok && face < t->face_count; face++) {
        t->face_open_row[face] = open_varies(t, face) ? rows++ : ANIMRAD_NO_ROW;
        largest_face = t->faces[face].tri_count > largest_face ? t->faces[face].tri_count : largest_face;
    }
    if (ok && rows > 0) {
        t->face_open_frames = animrad_calloc((size_t)rows * t->frames, sizeof *t->face_open_frames);
        ok = t->face_open_frames != NULL;
    }
    if (ok) {
        uint32_t team = threads ? threads : (uint32_t)omp_get_max_threads();
        size_t per_thread = (size_t)largest_face * CONTACT_POINTS;
        uint8_t *scratch = animrad_calloc((size_t)team * per_thread + 1, 1);
        ok = scratch != NULL;
#pragma omp parallel for schedule(dynamic, 64) num_threads(team) if (ok && t->face_count >= PARALLEL_MINIMUM)
        for (uint32_t face = 0; face < (ok ? t->face_count : 0); face++)
            face_open_build(t, closed, face, scratch + (size_t)omp_get_thread_num() * per_thread);
        free(scratch);
    }
    free(closed);
    return ok;
}
