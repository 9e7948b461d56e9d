/*
 * Pass 3 of a shot (docs/ALGORITHM.md §9): the power each face takes from the shot, A_f F_fs
 * times visibility, per active frame, and the energy bound that keeps a shot from creating energy.
 *
 * The corner quadrature (each corner's point value standing for its corner area) over-estimates
 * it next to the shooter, by 2 % on a coarse closed box: a corner on an edge shared with the
 * shooter sees half of it while most of its area sees far less. At reflectance 0.99 that is more
 * than a shot may reflect, and scaling such shots down darkened the furnace by 60 %. So the
 * unoccluded power is integrated over the face on fine sub-triangles (the same points for every
 * shooter: the exact point form factors from each point to all shooters of a closed scene sum to
 * 1, so every face still takes exactly its area from all of them together), times the visible
 * fraction of its corners' rays. Farther than NEAR_FIELD a cheaper rule does as well
 * (face_far_energy). Point values (what receivers gather and the user sees) stay the exact point
 * form factors at the corners.
 */
#include <math.h>
#include <omp.h>
#include <string.h>

#include "geometry.h"
#include "solver.h"

#define FINE_POINTS (FINE_SPLIT * FINE_SPLIT)
#define EDGE_POINTS (LIGHT_EDGE_SPLIT * LIGHT_EDGE_SPLIT)

/* A face's unoccluded A_f F_fs by the midpoint rule on FINE_SPLIT^2 sub-triangles of each of its
 * triangles, each point's form factor the exact point-to-patch one. */
static double face_fine_energy(const mesh *m, uint32_t geo, const topology *t, const patch_set *ps,
                               const face_ref *fr, const patch_ref *shooter, const shooter_frame *sf, double *scratch)
{
    double sum = 0;
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        double v[9], normal[3], points[FINE_POINTS][3];
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        double area = triangle_normal(v, normal);
        double value = 0;
        midpoint_points(v, FINE_SPLIT, points);
        for (int k = 0; k < FINE_POINTS; k++)
            value += patch_factor(t, ps, shooter, sf, points[k], normal, scratch);
        sum += area * value / FINE_POINTS;
    }
    return sum;
}

/* Whether a light leaves some of a face's corners lit and others in its shadow in active frame j
 * (corners it reaches unoccluded only): a hard shadow's edge crosses the face. */
static bool light_edge_crosses(const topology *t, const shot *sh, const shot_buffers *b, const face_ref *fr,
                               uint32_t j)
{
    const mesh_solver *ms = &t->meshes[fr->mesh];
    uint32_t n = sh->active_count;
    bool lit = false, dark = false;
    if (sh->unshadowed || sh->light->desc.type == ANIMRAD_LIGHT_DISTANT_SET)
        return false;
    for (uint32_t k = 0; k < fr->corner_count; k++) {
        uint32_t r = ms->corner_receiver[t->face_corners[fr->first_corner + k]];
        if (r == ANIMRAD_NO_RECEIVER || !(b->unoccluded[receiver_row(sh->share, r) * n + j] > 0))
            continue;
        const double *c = b->contrib + (receiver_row(sh->share, r) * n + j) * 3;
        bool seen = c[0] != 0 || c[1] != 0 || c[2] != 0;
        lit |= seen;
        dark |= !seen;
    }
    return lit && dark;
}

/* What a face takes from a light whose shadow's edge crosses it in active frame j: the light's
 * factor times its visibility integrated over the face by the midpoint rule on LIGHT_EDGE_SPLIT^2
 * sub-triangles of each triangle, each point with its own shadow ray, times the light's
 * radiance. By its corners alone the lit part would end at a vertex: a sun's patch through a
 * window whose edges run along mesh lines then loses or gains a row of faces of light. */
static void face_light_energy(const mesh *m, uint32_t geo, const topology *t, const shot *sh, thread_state *own,
                              const face_ref *fr, uint32_t j, double energy[3])
{
    uint32_t frame = sh->active_frames[j];
    double face_area = 0, lit = 0, v[9], normal[3];
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        face_area += triangle_normal(v, normal);
    }
    set_single_frame(own, frame);
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        double points[EDGE_POINTS][3];
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        double area = triangle_normal(v, normal);
        midpoint_points(v, LIGHT_EDGE_SPLIT, points);
        for (int k = 0; k < EDGE_POINTS; k++) {
            double target[3], start[3];
            double factor = light_factor(sh->light, frame, points[k], normal, t->sun_distance, target);
            if (!(factor > 0))
                continue;
            double offset = visibility_ray_offset(t->vis, points[k], face_area);
            for (int a = 0; a < 3; a++)
                start[a] = points[k][a] + offset * normal[a];
            float origin[3], end[1][3];
            visibility_local_point(t->vis, start, origin);
            visibility_local_point(t->vis, target, end[0]);
            visibility_trace(t->vis, &own->query, origin, (const float(*)[3])end, 1, own->single_frame);
            if (frame_in_mask(own->query.masks, frame))
                lit += area * factor / EDGE_POINTS;
        }
    }
    for (int c = 0; c < 3; c++)
        energy[c] = lit * sh->radiance[3 * (size_t)j + c];
}

/* A face's unoccluded A_f F_fs far from the shooter, by the triangle rule exact for quadratics:
 * each corner's point value (its receiver's) weighs 1/12 of the triangle, the centroid's 3/4. Its
 * error is so small there that mixing it with the near rule keeps a closed room's faces taking
 * their area from all shooters together (within 0.01 %), as the corner quadrature alone would. */
static double face_far_energy(const mesh *m, const mesh_solver *ms, uint32_t geo, const topology *t,
                              const patch_set *ps, const face_ref *fr, const patch_ref *shooter,
                              const shooter_frame *sf, const work_share *w, const double *unoccluded, uint32_t n,
                              uint32_t j, double *scratch)
{
    double sum = 0;
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        uint32_t tri = t->face_tris[fr->first_tri + i];
        double v[9], normal[3], centroid[3];
        triangle_corners_double(m, geo, tri, v);
        double area = triangle_normal(v, normal), corners = 0;
        for (int k = 0; k < 3; k++) {
            centroid[k] = (v[k] + v[3 + k] + v[6 + k]) / 3;
            uint32_t r = ms->corner_receiver[m->triangle_corners[3 * (size_t)tri + k]];
            if (r != ANIMRAD_NO_RECEIVER)
                corners += unoccluded[receiver_row(w, r) * n + j];
        }
        double middle = patch_factor(t, ps, shooter, sf, centroid, normal, scratch);
        sum += area * (corners / 12 + 0.75 * middle);
    }
    return sum;
}

static bool face_near_shooter(const mesh *m, uint32_t geo, const topology *t, const face_ref *fr,
                              const shooter_frame *sf)
{
    double center[3] = {0, 0, 0}, v[9], radius = 0;
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        for (int a = 0; a < 9; a++)
            center[a % 3] += v[a] / (3.0 * fr->tri_count);
    }
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        for (int k = 0; k < 3; k++) {
            double d[3] = {v[3 * k] - center[0], v[3 * k + 1] - center[1], v[3 * k + 2] - center[2]};
            radius = fmax(radius, sqrt(dot3(d, d)));
        }
    }
    /* The distance from the face's centre to the disk around the shooter (a curved cluster's
     * sphere). */
    double d[3] = {center[0] - sf->center[0], center[1] - sf->center[1], center[2] - sf->center[2]};
    if (sf->curved) {
        double gap = fmax(0.0, sqrt(dot3(d, d)) - sf->radius);
        return gap < NEAR_FIELD * radius;
    }
    double height = dot3(d, sf->plane_normal);
    double in_plane = fmax(0.0, sqrt(fmax(0.0, dot3(d, d) - height * height)) - sf->radius);
    return height * height + in_plane * in_plane < NEAR_FIELD * NEAR_FIELD * radius * radius;
}

/* Whether face's energy is the same in every active frame: neither it nor the shooter moves and
 * every receiver of its corners took the same in every frame. */
static bool face_uniform(const topology *t, const shot *sh, const shot_buffers *b, const face_ref *fr)
{
    const mesh_solver *ms = &t->meshes[fr->mesh];
    bool uniform = ms->geo_frames == 1 && (sh->patch == UINT32_MAX || sh->shooter_static);
    for (uint32_t k = 0; k < fr->corner_count && uniform; k++) {
        uint32_t r = ms->corner_receiver[t->face_corners[fr->first_corner + k]];
        uniform = r == ANIMRAD_NO_RECEIVER || b->receiver_uniform[receiver_row(sh->share, r)];
    }
    return uniform;
}

/* The power one face takes in each active frame it differs in (only [0] when uniform), per
 * channel: the integrated unoccluded A_f F_fs times its corners' gathered radiance over their
 * unoccluded form factors (the visible fraction times the radiance the corners see, §10a). */
static void face_energy_of(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b,
                           thread_state *own, uint32_t face, bool uniform)
{
    uint32_t n = sh->active_count;
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    const mesh_solver *ms = &t->meshes[fr->mesh];
    bool shooter_static = sh->patch == UINT32_MAX || sh->shooter_static;
    double integrated = NAN; /* unoccluded A_f F_fs, computed once when neither face nor shooter moves */
    for (uint32_t j = 0; j < (uniform ? 1 : n); j++) {
        uint32_t geo = ms->geo_frames > 1 ? sh->active_frames[j] : 0;
        size_t corner_base = (size_t)geo * m->desc.corner_count;
        double seen[3] = {0, 0, 0}, unoccluded = 0;
        for (uint32_t k = 0; k < fr->corner_count; k++) {
            uint32_t c = t->face_corners[fr->first_corner + k];
            uint32_t r = ms->corner_receiver[c];
            if (r == ANIMRAD_NO_RECEIVER)
                continue;
            double area = ms->corner_area[corner_base + c];
            size_t row = receiver_row(sh->share, r);
            for (int channel = 0; channel < 3; channel++)
                seen[channel] += area * b->contrib[(row * n + j) * 3 + channel];
            unoccluded += area * b->unoccluded[row * n + j];
        }
        double *energy = b->face_energy + (face_row(sh->share, face) * n + j) * 3;
        for (int channel = 0; channel < 3; channel++)
            energy[channel] = seen[channel];
        if (sh->patch == UINT32_MAX && light_edge_crosses(t, sh, b, fr, j))
            face_light_energy(m, geo, t, sh, own, fr, j, energy);
        if (sh->patch == UINT32_MAX || !(unoccluded > 0) || (seen[0] == 0 && seen[1] == 0 && seen[2] == 0))
            continue;
        if (isnan(integrated) || !(shooter_static && ms->geo_frames == 1)) {
            const shooter_frame *sf = &b->shooter[sh->shooter_static ? 0 : j];
            const patch_ref *shooter = &ps->patches[sh->patch];
            integrated = face_near_shooter(m, geo, t, fr, sf)
                             ? face_fine_energy(m, geo, t, ps, fr, shooter, sf, own->polygon_scratch)
                             : face_far_energy(m, ms, geo, t, ps, fr, shooter, sf, sh->share, b->unoccluded, n,
                                               j, own->polygon_scratch);
        }
        for (int channel = 0; channel < 3; channel++)
            energy[channel] = integrated * (seen[channel] / unoccluded);
    }
}

void face_energy_pass(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, thread_state *ts,
                      uint32_t threads)
{
    uint32_t n = sh->active_count, receivers = share_receiver_count(sh->share, t);
    uint32_t faces = share_face_count(sh->share, t);
#pragma omp parallel for schedule(static) num_threads(threads) if (receivers >= PARALLEL_MINIMUM)
    for (uint32_t i = 0; i < receivers; i++) {
        uint32_t r = share_receiver(sh->share, i);
        size_t row = receiver_row(sh->share, r);
        const double *contrib = b->contrib + row * n * 3, *unoccluded = b->unoccluded + row * n;
        bool uniform = true;
        for (uint32_t j = 1; j < n && uniform; j++)
            uniform = memcmp(contrib + 3 * (size_t)j, contrib, 3 * sizeof *contrib) == 0 && unoccluded[j] == unoccluded[0];
        b->receiver_uniform[row] = uniform;
    }
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads) if (faces >= PARALLEL_MINIMUM)
    for (uint32_t i = 0; i < faces; i++) {
        uint32_t face = share_face(sh->share, i);
        /* A light's shadow edge across a face is integrated frame by frame, each frame with its own
         * rays (a one-frame scene of it takes the same). */
        bool uniform = face_uniform(t, sh, b, &t->faces[face]) &&
                       !(sh->patch == UINT32_MAX && light_edge_crosses(t, sh, b, &t->faces[face], 0));
        b->face_uniform[face_row(sh->share, face)] = uniform;
        face_energy_of(t, ps, sh, b, &ts[omp_get_thread_num()], face, uniform);
    }
}

/* Keeps every shot from creating energy: where the faces together would reflect more than
 * ANIMRAD_MAX_REFLECTANCE of what a patch sends in a frame and channel (overlapping coplanar faces;
 * the sub-triangle quadrature's error, at most 0.4 % on a closed box of 3x3 faces a wall), that
 * frame's transfer is scaled down, so the residual always shrinks. What a patch sends is the sum
 * of its faces' |radiance| * area, which bounds what any sum of their shares can carry. Summed in
 * patch order within a chunk, then in chunk order: deterministic, and the same sums whichever
 * process owns a chunk (§13a). */
void bound_energy(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, work_share *w,
                  double *scale)
{
    uint32_t n = sh->active_count;
    for (uint32_t j = 0; j < n; j++)
        scale[j] = 1;
    if (sh->patch == UINT32_MAX)
        return;
    for (uint32_t chunk = w->rank_chunk[w->rank]; chunk < w->rank_chunk[w->rank + 1]; chunk++) {
        double *reflected = b->chunk_reflected + (size_t)chunk * n * 3;
        memset(reflected, 0, (size_t)n * 3 * sizeof *reflected);
        uint32_t first = ps->patches[ps->chunk_first[chunk]].first_face;
        uint32_t end = ps->chunk_first[chunk + 1] < ps->count ? ps->patches[ps->chunk_first[chunk + 1]].first_face
                                                              : t->face_count;
        for (uint32_t q = first; q < end; q++) {
            uint32_t face = ps->faces[q];
            size_t row = face_row(w, face);
            for (uint32_t j = 0; j < n; j++) {
                if (!(face_open_area(t, face, sh->active_frames[j]) > 0))
                    continue; /* it takes nothing (transfer) */
                const double *energy = b->face_energy + (row * n + (b->face_uniform[row] ? 0 : j)) * 3;
                for (int c = 0; c < 3; c++)
                    reflected[3 * j + c] += t->face_rho_max[face] * fabs(energy[c]);
            }
        }
    }
    work_share_chunk_terms(w, b->chunk_reflected, (size_t)n * 3);
    for (uint32_t j = 0; j < n; j++) {
        double reflected[3] = {0, 0, 0};
        for (uint32_t chunk = 0; chunk < ps->chunk_count; chunk++)
            for (int c = 0; c < 3; c++)
                reflected[c] += b->chunk_reflected[((size_t)chunk * n + j) * 3 + c];
        for (int c = 0; c < 3; c++) {
            double bound = ANIMRAD_MAX_REFLECTANCE * b->shot_power[3 * (size_t)j + c];
            if (reflected[c] > bound)
                scale[j] = fmin(scale[j], bound / reflected[c]);
        }
    }
}
