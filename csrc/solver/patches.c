/*
 * Shooting patches (docs/ALGORITHM.md §4): adjacent faces of one mesh and one material, up to
 * options.patch_faces of them, shoot together (the patches and elements of Cohen, Greenberg, Immel
 * & Brock 1986). Coplanar faces first: such a patch keeps its boundary as closed loops, for the
 * exact form factor of its outline. The faces that found no coplanar neighbour (a curved surface:
 * a subdivided character, a sphere, a cylinder) then form curved clusters of faces facing about
 * the same way (Smits, Arvo & Greenberg 1994; Sillion 1995), whose form factor is the sum of their
 * triangles'. Each patch keeps its area per geo frame.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csr.h"
#include "geometry.h"
#include "solver.h"
#include "util.h"

static double face_normal(const topology *t, uint32_t face, uint32_t geo, double normal[3])
{
    const face_ref *fr = &t->faces[face];
    return triangles_normal(&t->scene_meshes[fr->mesh], geo, t->face_tris + fr->first_tri, fr->tri_count, normal);
}

/* Same reflectance and emission in every frame: faces of one patch shoot one radiance. */
static bool same_material(const mesh *m, uint32_t frames, uint32_t a, uint32_t b)
{
    for (uint32_t f = 0; f < (m->desc.reflectance_per_frame ? frames : 1); f++) {
        const float *rho = mesh_reflectance(m, f);
        if (memcmp(rho + 3 * (size_t)a, rho + 3 * (size_t)b, 3 * sizeof *rho) != 0)
            return false;
    }
    for (uint32_t f = 0; m->emission && f < (m->desc.emission_per_frame ? frames : 1); f++) {
        const float *e = mesh_emission(m, f);
        if (memcmp(e + 3 * (size_t)a, e + 3 * (size_t)b, 3 * sizeof *e) != 0)
            return false;
    }
    return true;
}

/* Whether a vertex x lies on the plane through point with unit normal: within 1e-6 of max_extent,
 * and of the float rounding of its coordinates. */
static bool on_plane(const double x[3], const double point[3], const double normal[3], double max_extent)
{
    double d[3] = {x[0] - point[0], x[1] - point[1], x[2] - point[2]};
    double magnitude = fmax(fabs(x[0]), fmax(fabs(x[1]), fabs(x[2])));
    return fabs(dot3(normal, d)) <= 1e-6 * max_extent + 16 * FLT_EPSILON * magnitude;
}

/* Whether a face's triangles lie in one plane in every geo frame. A face that does not (a quad
 * bent out of its plane) has no outline to take a form factor of: its own corners' receivers lie
 * on its surface, and the contour of a bent outline read from there is wrong by up to a half. */
static bool face_planar(const topology *t, uint32_t face, double max_extent)
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    for (uint32_t g = 0; g < t->meshes[fr->mesh].geo_frames; g++) {
        double normal[3], first[9];
        face_normal(t, face, g, normal);
        triangle_corners_double(m, g, t->face_tris[fr->first_tri], first);
        for (uint32_t j = 0; j < fr->tri_count; j++) {
            double v[9];
            triangle_corners_double(m, g, t->face_tris[fr->first_tri + j], v);
            for (int corner = 0; corner < 3; corner++)
                if (!on_plane(v + 3 * corner, first, normal, max_extent))
                    return false;
        }
    }
    return true;
}

/* Can face join the patch seeded by seed, with the patch's first-frame box lo .. hi still within
 * max_extent? Coplanar with the seed in every geo frame, or for a curved cluster its normal within
 * CLUSTER_CONE of the seed's. */
static bool fits_patch(const topology *t, uint32_t seed, uint32_t face, bool curved, double max_extent,
                       const double lo[3], const double hi[3])
{
    const face_ref *fs = &t->faces[seed], *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    const mesh_solver *ms = &t->meshes[fr->mesh];
    if (fr->tri_count == 0 || !same_material(m, t->frames, fs->local, fr->local))
        return false;
    double box_lo[3], box_hi[3];
    for (int k = 0; k < 3; k++) {
        box_lo[k] = lo[k];
        box_hi[k] = hi[k];
    }
    for (uint32_t g = 0; g < ms->geo_frames; g++) {
        double seed_normal[3], normal[3], seed_point[9];
        face_normal(t, seed, g, seed_normal);
        face_normal(t, face, g, normal);
        if (dot3(seed_normal, normal) < (curved ? CLUSTER_CONE : 1 - 1e-6))
            return false;
        triangle_corners_double(m, g, t->face_tris[fs->first_tri], seed_point);
        for (uint32_t j = 0; j < fr->tri_count; j++) {
            double v[9];
            triangle_corners_double(m, g, t->face_tris[fr->first_tri + j], v);
            for (int corner = 0; corner < 3; corner++) {
                const double *x = v + 3 * corner;
                if (!curved && !on_plane(x, seed_point, seed_normal, max_extent))
                    return false;
                if (g == 0)
                    for (int k = 0; k < 3; k++) {
                        box_lo[k] = fmin(box_lo[k], x[k]);
                        box_hi[k] = fmax(box_hi[k], x[k]);
                    }
            }
        }
    }
    double diagonal[3] = {box_hi[0] - box_lo[0], box_hi[1] - box_lo[1], box_hi[2] - box_lo[2]};
    return sqrt(dot3(diagonal, diagonal)) <= max_extent;
}

typedef struct directed_edge {
    uint32_t from, to;
    bool alive;
} directed_edge;

/* Is vertex b of a loop a straight continuation of a -> b -> c in every geo frame? */
static bool collinear_in_every_frame(const mesh *m, uint32_t geo_frames, uint32_t a, uint32_t b, uint32_t c)
{
    for (uint32_t g = 0; g < geo_frames; g++) {
        const float *x = mesh_positions(m, g);
        double e1[3], e2[3], cr[3];
        vertex_difference(x, b, a, e1);
        vertex_difference(x, c, b, e2);
        cross3(e1, e2, cr);
        if (dot3(e1, e2) <= 0 || sqrt(dot3(cr, cr)) > 1e-9 * sqrt(dot3(e1, e1) * dot3(e2, e2)))
            return false;
    }
    return true;
}

/* Chains the live edges starting at `start` into one closed loop at loop, merging straight runs
 * (the polygon, and so its form factor, is the same); returns the loop's size. */
static uint32_t chain_loop(const mesh *m, uint32_t geo_frames, directed_edge *edges, uint32_t edge_count,
                           uint32_t start, uint32_t *loop)
{
    uint32_t size = 0, at = start;
    while (at != UINT32_MAX) { /* every boundary vertex has as many edges in as out: it closes */
        edges[at].alive = false;
        loop[size++] = edges[at].from;
        uint32_t next = UINT32_MAX;
        for (uint32_t j = 0; j < edge_count && next == UINT32_MAX; j++)
            if (edges[j].alive && edges[j].from == edges[at].to)
                next = j;
        at = next;
    }
    uint32_t kept = 0;
    for (uint32_t i = 0; i < size; i++) {
        uint32_t before = kept ? loop[kept - 1] : loop[size - 1], after = loop[(i + 1) % size];
        if (!collinear_in_every_frame(m, geo_frames, before, loop[i], after))
            loop[kept++] = loop[i];
    }
    return kept;
}

/* The boundary of a patch: its triangles' directed edges without the interior pairs, chained into
 * closed loops (outer counter-clockwise, holes clockwise). Appends to loop_sizes / loop_vertices;
 * edges is scratch for 3 * tri_count edges. */
static void build_patch_boundary(patch_set *ps, const topology *t, patch_ref *p, directed_edge *edges,
                                 uint32_t *loop_count_total, uint32_t *loop_vertex_total)
{
    const mesh *m = &t->scene_meshes[p->mesh];
    uint32_t geo_frames = t->meshes[p->mesh].geo_frames;
    uint32_t edge_count = 0;
    for (uint32_t j = 0; j < p->tri_count; j++) {
        const uint32_t *tv = m->triangle_vertices + 3 * (size_t)ps->tris[p->first_tri + j];
        for (int k = 0; k < 3; k++)
            edges[edge_count++] = (directed_edge){tv[k], tv[(k + 1) % 3], true};
    }
    for (uint32_t i = 0; i < edge_count; i++)
        for (uint32_t j = i + 1; j < edge_count && edges[i].alive; j++)
            if (edges[j].alive && edges[j].from == edges[i].to && edges[j].to == edges[i].from)
                edges[i].alive = edges[j].alive = false;
    p->first_loop = *loop_count_total;
    p->first_loop_vertex = *loop_vertex_total;
    for (uint32_t start = 0; start < edge_count; start++) {
        if (!edges[start].alive)
            continue;
        uint32_t kept = chain_loop(m, geo_frames, edges, edge_count, start, ps->loop_vertices + *loop_vertex_total);
        if (kept < 3)
            continue;
        ps->loop_sizes[(*loop_count_total)++] = kept;
        *loop_vertex_total += kept;
        if (kept > ps->max_loop_size)
            ps->max_loop_size = kept;
    }
    p->loop_count = *loop_count_total - p->first_loop;
    p->loop_vertex_count = *loop_vertex_total - p->first_loop_vertex;
    if (p->loop_vertex_count > ps->max_loop_vertices)
        ps->max_loop_vertices = p->loop_vertex_count;
}

uint64_t patch_work(const topology *t, const patch_set *ps, uint32_t patch)
{
    const patch_ref *pr = &ps->patches[patch];
    uint64_t corners = 0;
    for (uint32_t q = 0; q < pr->face_count; q++)
        corners += t->faces[ps->faces[pr->first_face + q]].corner_count;
    return corners * (t->scene_meshes[pr->mesh].info.is_static ? 1 : t->frames);
}

/* The residual reduction's chunks: up to REDUCTION_CHUNK consecutive patches of one mesh and
 * 1 / REDUCTION_SHARES of the work, so the sums per mesh (for the components) come out of the same
 * fixed-order reduction (§10, §13); a patch alone may hold more. */
static bool build_chunks(patch_set *ps, const topology *t)
{
    uint64_t total = 0;
    for (uint32_t p = 0; p < ps->count; p++)
        total += patch_work(t, ps, p);
    uint64_t limit = total / REDUCTION_SHARES;
    for (int pass = 0; pass < 2; pass++) {
        uint32_t count = 0, first = 0;
        uint64_t work = 0;
        for (uint32_t p = 0; p < ps->count; p++) {
            uint64_t own = patch_work(t, ps, p);
            if (p > 0 && ps->patches[p].mesh == ps->patches[first].mesh && p - first < REDUCTION_CHUNK &&
                work + own <= limit) {
                work += own;
                continue;
            }
            if (pass == 1)
                ps->chunk_first[count] = p;
            first = p;
            work = own;
            count++;
        }
        if (pass == 0) {
            ps->chunk_count = count;
            ps->chunk_first = animrad_calloc((size_t)count + 1, sizeof *ps->chunk_first);
            if (!ps->chunk_first)
                return false;
        }
    }
    ps->chunk_first[ps->chunk_count] = ps->count;
    return true;
}

/* The faces around each vertex of mesh i (valid triangles only, global face ids). */
static bool vertex_faces(const topology *t, uint32_t i, csr *out)
{
    const mesh *m = &t->scene_meshes[i];
    if (!csr_alloc(out, m->desc.vertex_count, 3 * (size_t)m->desc.triangle_count))
        return false;
    for (uint32_t tri = 0; tri < m->desc.triangle_count; tri++)
        for (int k = 0; k < 3 && m->triangle_valid[tri]; k++)
            csr_count(out, m->triangle_vertices[3 * (size_t)tri + k]);
    csr_begin(out, m->desc.vertex_count);
    for (uint32_t tri = 0; tri < m->desc.triangle_count; tri++)
        for (int k = 0; k < 3 && m->triangle_valid[tri]; k++)
            csr_place(out, m->triangle_vertices[3 * (size_t)tri + k], t->meshes[i].first_face + m->triangle_faces[tri]);
    return true;
}

/* Grows patch `index` from its seed breadth first over faces sharing a vertex (the patch's face
 * list is the queue) and not yet in a patch (face_patch == open), each joining when it fits
 * (fits_patch) and the patch has room. */
static void grow_patch(patch_set *ps, const topology *t, const csr *around, uint32_t index, uint32_t limit,
                       uint32_t open, double max_extent, uint32_t *next_face)
{
    patch_ref *p = &ps->patches[index];
    const mesh *m = &t->scene_meshes[p->mesh];
    uint32_t seed = ps->faces[p->first_face];
    if (t->faces[seed].tri_count == 0)
        return;
    /* The box holds the faces added to the seed (fits_patch adds the candidate's own corners). */
    double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (uint32_t q = p->first_face; q < *next_face; q++) {
        const face_ref *fr = &t->faces[ps->faces[q]];
        for (uint32_t j = 0; j < fr->tri_count; j++) {
            const uint32_t *tv = m->triangle_vertices + 3 * (size_t)t->face_tris[fr->first_tri + j];
            for (int k = 0; k < 3; k++) {
                for (uint32_t n = around->start[tv[k]]; n < around->start[tv[k] + 1]; n++) {
                    uint32_t other = around->values[n];
                    if (ps->face_patch[other] != open || *next_face - p->first_face >= limit ||
                        !fits_patch(t, seed, other, p->curved, max_extent, lo, hi))
                        continue;
                    /* Grow the box by the new face (fits_patch checked it with the face). */
                    const face_ref *added = &t->faces[other];
                    for (uint32_t a = 0; a < added->tri_count; a++) {
                        double vtx[9];
                        triangle_corners_double(m, 0, t->face_tris[added->first_tri + a], vtx);
                        for (int c = 0; c < 9; c++) {
                            lo[c % 3] = fmin(lo[c % 3], vtx[c]);
                            hi[c % 3] = fmax(hi[c % 3], vtx[c]);
                        }
                    }
                    ps->face_patch[other] = index;
                    ps->faces[(*next_face)++] = other;
                }
            }
        }
    }
}

/* A face that found no coplanar neighbour, or is not planar itself, waiting for a curved cluster. */
#define LOOSE_FACE (UINT32_MAX - 1)

/* Starts patch ps->count at seed (its face_patch open until then) and grows it. */
static patch_ref *start_patch(patch_set *ps, const topology *t, const csr *around, uint32_t mesh_index, uint32_t seed,
                              bool curved, uint32_t limit, double max_extent, uint32_t *next_face)
{
    uint32_t index = ps->count++, open = ps->face_patch[seed];
    patch_ref *p = &ps->patches[index];
    *p = (patch_ref){.mesh = mesh_index, .first_face = *next_face, .curved = curved};
    ps->faces[(*next_face)++] = seed;
    ps->face_patch[seed] = index;
    grow_patch(ps, t, around, index, limit, open, max_extent, next_face);
    p->face_count = *next_face - p->first_face;
    return p;
}

/* A grown patch's tree, triangles and (coplanar only) boundary. */
static bool finish_patch(patch_set *ps, const topology *t, patch_ref *p, directed_edge *edges, uint32_t *next_tri,
                         uint32_t *next_node, uint32_t *loops, uint32_t *loop_vertices)
{
    if (p->face_count > ps->max_faces)
        ps->max_faces = p->face_count;
    if (!patch_tree_build(ps, t, p, next_node))
        return false;
    p->first_tri = *next_tri;
    for (uint32_t q = 0; q < p->face_count; q++) {
        const face_ref *fr = &t->faces[ps->faces[p->first_face + q]];
        for (uint32_t j = 0; j < fr->tri_count; j++)
            ps->tris[(*next_tri)++] = t->face_tris[fr->first_tri + j];
    }
    p->tri_count = *next_tri - p->first_tri;
    if (p->curved) {
        p->first_loop = *loops;
        p->first_loop_vertex = *loop_vertices;
    } else {
        build_patch_boundary(ps, t, p, edges, loops, loop_vertices);
    }
    return true;
}

/* Every patch of mesh i: coplanar patches seeded by each planar face not yet in one, in face order;
 * a face left alone with valid triangles (no coplanar neighbour fits, or not planar) then seeds,
 * or joins, a curved cluster, unless the patches are flat or of one face. A face that is not
 * planar is a curved patch even alone. */
static bool build_mesh_patches(patch_set *ps, const topology *t, uint32_t i, uint32_t limit, bool flat,
                               directed_edge *edges, uint32_t *next_face, uint32_t *next_tri, uint32_t *next_node,
                               uint32_t *loops, uint32_t *loop_vertices)
{
    const mesh_solver *ms = &t->meshes[i];
    csr around = {0};
    if (!vertex_faces(t, i, &around))
        return false;
    double max_extent = PATCH_MAX_EXTENT * t->scene_diagonal;
    uint32_t end = ms->first_face + t->scene_meshes[i].desc.face_count;
    bool clusters = !flat && limit > 1, ok = true;
    for (uint32_t seed = ms->first_face; ok && seed < end; seed++) {
        if (ps->face_patch[seed] != UINT32_MAX)
            continue;
        bool planar = t->faces[seed].tri_count == 0 || face_planar(t, seed, max_extent);
        patch_ref *p = start_patch(ps, t, &around, i, seed, !planar, planar ? limit : 1, max_extent, next_face);
        if (clusters && p->face_count == 1 && t->faces[seed].tri_count > 0) {
            ps->count--; /* undone: the face waits for the curved pass */
            (*next_face)--;
            ps->face_patch[seed] = LOOSE_FACE;
            continue;
        }
        ok = finish_patch(ps, t, p, edges, next_tri, next_node, loops, loop_vertices);
    }
    for (uint32_t seed = ms->first_face; ok && clusters && seed < end; seed++) {
        if (ps->face_patch[seed] != LOOSE_FACE)
            continue;
        patch_ref *p = start_patch(ps, t, &around, i, seed, true, limit, max_extent, next_face);
        p->curved = p->face_count > 1 || !face_planar(t, seed, max_extent); /* alone and flat: as any */
        ok = finish_patch(ps, t, p, edges, next_tri, next_node, loops, loop_vertices);
    }
    csr_free(&around);
    return ok;
}

/* Each patch's area per geo frame: the sum of its faces'. */
static bool build_patch_areas(patch_set *ps, const topology *t)
{
    size_t slots = 0;
    ps->area_first = animrad_calloc(ps->count, sizeof *ps->area_first);
    for (uint32_t p = 0; ps->area_first && p < ps->count; p++) {
        ps->area_first[p] = slots;
        slots += t->meshes[ps->patches[p].mesh].geo_frames;
    }
    ps->area = ps->area_first ? animrad_calloc(slots, sizeof *ps->area) : NULL;
    if (!ps->area)
        return false;
    for (uint32_t p = 0; p < ps->count; p++) {
        const patch_ref *pr = &ps->patches[p];
        const mesh_solver *ms = &t->meshes[pr->mesh];
        const uint32_t face_count_of_mesh = t->scene_meshes[pr->mesh].desc.face_count;
        for (uint32_t g = 0; g < ms->geo_frames; g++)
            for (uint32_t q = 0; q < pr->face_count; q++)
                ps->area[ps->area_first[p] + g] +=
                    ms->face_area[(size_t)g * face_count_of_mesh + t->faces[ps->faces[pr->first_face + q]].local];
    }
    return true;
}

bool patches_build(patch_set *ps, const topology *t, uint32_t limit, bool flat)
{
    memset(ps, 0, sizeof *ps);
    size_t total_tris = 0;
    for (uint32_t f = 0; f < t->face_count; f++)
        total_tris += t->faces[f].tri_count;
    ps->patches = animrad_calloc(t->face_count, sizeof *ps->patches);
    ps->faces = animrad_calloc(t->face_count, sizeof *ps->faces);
    ps->face_patch = animrad_calloc(t->face_count, sizeof *ps->face_patch);
    ps->nodes = animrad_calloc(2 * (size_t)t->face_count, sizeof *ps->nodes);
    ps->tris = animrad_calloc(total_tris, sizeof *ps->tris);
    ps->loop_sizes = animrad_calloc(total_tris, sizeof *ps->loop_sizes);
    ps->loop_vertices = animrad_calloc(3 * total_tris, sizeof *ps->loop_vertices);
    directed_edge *edges = animrad_calloc(3 * total_tris, sizeof *edges);
    bool ok = ps->patches && ps->faces && ps->face_patch && ps->nodes && ps->tris && ps->loop_sizes && ps->loop_vertices && edges;
    for (uint32_t f = 0; ok && f < t->face_count; f++)
        ps->face_patch[f] = UINT32_MAX;
    uint32_t next_face = 0, next_tri = 0, next_node = 0, loops = 0, loop_vertices = 0;
    for (uint32_t i = 0; ok && i < t->mesh_count; i++)
        ok = build_mesh_patches(ps, t, i, limit, flat, edges, &next_face, &next_tri, &next_node, &loops, &loop_vertices);
    free(edges);
    ok = ok && build_patch_areas(ps, t) && build_chunks(ps, t);
    if (!ok) {
        patches_free(ps);
        return false;
    }
    ps->limit = limit;
    ps->flat = flat;
    return true;
}

void patches_free(patch_set *ps)
{
    free(ps->patches);
    free(ps->faces);
    free(ps->tris);
    free(ps->face_patch);
    free(ps->nodes);
    free(ps->loop_sizes);
    free(ps->loop_vertices);
    free(ps->area_first);
    free(ps->area);
    free(ps->chunk_first);
    memset(ps, 0, sizeof *ps);
}
