/*
 * One shot (docs/ALGORITHM.md §5): the shooter's geometry in the frames it shoots into, then the
 * passes (form factors, visibility, face energy), the energy bound, the transfer and the joining
 * of the parts it reached. Overshooting (§12) is decided here.
 */
#include <math.h>
#include <string.h>

#include "geometry.h"
#include "solver.h"
#include "util.h"

/* A face's area-weighted centre and normal (not unit), area and the radius around the centre
 * holding its corners. */
static void face_sphere(const topology *t, uint32_t face, uint32_t geo, double center[3], double *radius,
                        double *area, double area_normal[3])
{
    const face_ref *fr = &t->faces[face];
    const mesh *m = &t->scene_meshes[fr->mesh];
    double v[9], normal[3];
    *area = *radius = 0;
    for (int k = 0; k < 3; k++)
        center[k] = area_normal[k] = 0;
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        double a = triangle_normal(v, normal);
        for (int k = 0; k < 3; k++) {
            center[k] += a * (v[k] + v[3 + k] + v[6 + k]) / 3;
            area_normal[k] += a * normal[k];
        }
        *area += a;
    }
    for (int k = 0; k < 3; k++)
        center[k] = *area > 0 ? center[k] / *area : v[k];
    for (uint32_t i = 0; i < fr->tri_count; i++) {
        triangle_corners_double(m, geo, t->face_tris[fr->first_tri + i], v);
        for (int c = 0; c < 3; c++) {
            double d[3];
            sub3(v + 3 * c, center, d);
            *radius = fmax(*radius, sqrt(dot3(d, d)));
        }
    }
}

/* The spheres, areas and area-weighted normals of a patch's tree nodes in one geo frame, leaves up
 * (§4a): children come after their parent. The normals are made unit afterwards. */
static void prepare_nodes(const topology *t, const patch_set *ps, const patch_ref *pr, uint32_t geo,
                          shooter_frame *sf)
{
    const patch_node *nodes = ps->nodes + pr->first_node;
    for (uint32_t i = pr->node_count; i-- > 0;) {
        double *center = sf->node_center + 3 * (size_t)i, *normal = sf->node_normal + 3 * (size_t)i;
        if (nodes[i].left == 0) {
            face_sphere(t, ps->faces[pr->first_face + nodes[i].first], geo, center, &sf->node_radius[i],
                        &sf->node_area[i], normal);
            continue;
        }
        uint32_t a = nodes[i].left, b = a + 1;
        double area = sf->node_area[a] + sf->node_area[b];
        for (int k = 0; k < 3; k++)
            normal[k] = sf->node_normal[3 * a + k] + sf->node_normal[3 * b + k];
        for (int k = 0; k < 3; k++)
            center[k] = area > 0 ? (sf->node_area[a] * sf->node_center[3 * a + k] +
                                    sf->node_area[b] * sf->node_center[3 * b + k]) / area
                                 : sf->node_center[3 * a + k];
        double radius = 0;
        for (uint32_t child = a; child <= b; child++) {
            double d[3];
            sub3(sf->node_center + 3 * (size_t)child, center, d);
            radius = fmax(radius, sqrt(dot3(d, d)) + sf->node_radius[child]);
        }
        sf->node_area[i] = area;
        sf->node_radius[i] = radius;
    }
    for (uint32_t i = 0; i < pr->node_count; i++) {
        double *normal = sf->node_normal + 3 * (size_t)i, length = sqrt(dot3(normal, normal));
        for (int k = 0; k < 3; k++)
            normal[k] = length > 0 ? normal[k] / length : 0;
    }
}

/* The shooter's boundary, plane, nodes, samples and ray targets in one frame (§6). */
static void shooter_prepare(const topology *t, const patch_set *ps, const solve_state *st, uint32_t patch,
                            uint32_t frame, shooter_frame *sf)
{
    const patch_ref *pr = &ps->patches[patch];
    const mesh *m = &t->scene_meshes[pr->mesh];
    uint32_t geo = t->meshes[pr->mesh].geo_frames > 1 ? frame : 0;
    sf->geo = geo;
    const float *positions = mesh_positions(m, geo);
    sf->area = patch_area(t, ps, patch, frame);
    sf->size = sqrt(sf->area);
    for (int a = 0; a < 3; a++)
        sf->center[a] = 0;
    for (uint32_t j = 0; j < pr->loop_vertex_count; j++)
        for (int a = 0; a < 3; a++) {
            double x = positions[3 * (size_t)ps->loop_vertices[pr->first_loop_vertex + j] + a];
            sf->loop_points[3 * (size_t)j + a] = x;
            sf->center[a] += x / pr->loop_vertex_count;
        }
    sf->radius = 0;
    for (uint32_t j = 0; j < pr->loop_vertex_count; j++) {
        const double *x = sf->loop_points + 3 * (size_t)j;
        double d[3] = {x[0] - sf->center[0], x[1] - sf->center[1], x[2] - sf->center[2]};
        sf->radius = fmax(sf->radius, sqrt(dot3(d, d)));
    }
    triangles_normal(m, geo, ps->tris + pr->first_tri, pr->tri_count, sf->plane_normal);
    prepare_nodes(t, ps, pr, geo, sf);
    sf->curved = pr->curved;
    if (pr->curved) { /* no boundary: the sphere around its faces */
        memcpy(sf->center, sf->node_center, sizeof sf->center);
        sf->radius = sf->node_radius[0];
    }
    size_t first = (size_t)pr->first_face * st->samples, count = (size_t)pr->face_count * st->samples;
    for (size_t k = 0; k < count; k++) {
        const sample_ref *sample = &st->face_samples[first + k];
        double v[9];
        triangle_corners_double(m, geo, sample->tri, v);
        double *point = sf->points + 3 * k, *normal = sf->normals + 3 * k;
        triangle_normal(v, normal);
        for (int a = 0; a < 3; a++)
            point[a] = sample->wa * v[a] + sample->wb * v[3 + a] + sample->wc * v[6 + a];
        double offset = visibility_ray_offset(t->vis, point, sf->area), target[3];
        for (int a = 0; a < 3; a++)
            target[a] = point[a] + offset * normal[a];
        visibility_local_point(t->vis, target, sf->targets + 3 * k);
    }
}

/* A frame list's mask and each of its frames' slot (UINT32_MAX for the frames not in it). */
static void index_frames(const uint32_t *frame_list, uint32_t n, uint32_t frames, uint64_t *mask, uint32_t *slot)
{
    memset(mask, 0, frame_mask_words(frames) * sizeof *mask);
    frame_mask_add_list(mask, frame_list, n);
    for (uint32_t f = 0; f < frames; f++)
        slot[f] = UINT32_MAX;
    for (uint32_t j = 0; j < n; j++)
        slot[frame_list[j]] = j;
}

/* Runs both passes, the energy bound and the transfer of a prepared shot. */
static void run_shot(solve_run *run, shot *sh)
{
    solver *s = run->s;
    const topology *t = &s->topology;
    const patch_set *ps = &s->patches;
    shot_buffers *b = &s->shot;
    index_frames(b->active_frames, sh->active_count, t->frames, b->frame_mask, b->frame_slot);
    sh->active_frames = b->active_frames;
    sh->frames = b->frame_mask;
    sh->frame_slot = b->frame_slot;
    if (!sh->link_frames) {
        sh->link_frames = b->active_frames;
        sh->link_frame_count = sh->active_count;
    }
    index_frames(sh->link_frames, sh->link_frame_count, t->frames, b->link_mask, b->link_slot);
    sh->link_mask = b->link_mask;
    sh->link_slot = b->link_slot;
    sh->share = &s->share;
    double t0 = animrad_now_seconds();
    form_factor_pass(t, ps, sh, b, run->threads, run->thread_count);
    double t1 = animrad_now_seconds();
    visibility_pass(t, ps, &s->state, sh, b, run->threads, run->thread_count, &s->links);
    double t2 = animrad_now_seconds();
    face_energy_pass(t, ps, sh, b, run->threads, run->thread_count);
    double t3 = animrad_now_seconds();
    bound_energy(t, ps, sh, b, &s->share, b->scale);
    transfer(t, ps, sh, b, &s->state, &s->components, &s->share, run->thread_count,
             run->settings.mode == ANIMRAD_MODE_SIMULTANEOUS, !run->settings.overshoot);
    components_join(&s->components, ps, &s->state, sh);
    double t4 = animrad_now_seconds();
    run->scene->stats.seconds_form_factors += (t1 - t0) + (t3 - t2);
    run->scene->stats.seconds_visibility += t2 - t1;
    run->scene->stats.seconds_bookkeeping += t4 - t3;
}

/* The radiance a face shoots in one frame, leaving its unshot radiance at what it keeps:
 * overshooting (Feda & Purgathofer 1992) also shoots the ambient light the face is expected to
 * receive, and keeps its negative as unshot. Capped at half the unshot radiance: a larger
 * over-relaxation factor than 1.5 diverges on bright closed rooms. */
static void take_unshot(solve_run *run, uint32_t patch, uint32_t face, uint32_t frame, double *radiance)
{
    solver *s = run->s;
    const topology *t = &s->topology;
    double *dl = s->state.unshot + (face_row(&s->share, face) * t->frames + frame) * 3;
    const float *rho = patch_reflectance(t, &s->patches, patch, frame);
    for (int c = 0; c < 3; c++) {
        double over = 0;
        if (run->settings.overshoot)
            over = fmax(-0.5 * fabs(dl[c]),
                        fmin(0.5 * fabs(dl[c]),
                             rho[c] * ambient_term(&s->components, t->frames, s->patches.patches[patch].mesh, frame, c)));
        radiance[c] = dl[c] + over;
        dl[c] = -over;
    }
}

/* Takes every face's unshot radiance in active frame j and forms each node's, area-weighted,
 * and per channel the centre of its power (weighted by |radiance| * area; a face's is its
 * centre), leaves up (§10a); and the shot's power per channel (for the energy bound, §9). */
static void take_patch_unshot(solve_run *run, uint32_t patch, uint32_t j, uint32_t n, const shooter_frame *sf)
{
    solver *s = run->s;
    shot_buffers *b = &s->shot;
    const patch_ref *pr = &s->patches.patches[patch];
    const patch_node *nodes = s->patches.nodes + pr->first_node;
    uint32_t frame = b->active_frames[j];
    double *power = b->shot_power + 3 * (size_t)j;
    power[0] = power[1] = power[2] = 0;
    for (uint32_t i = pr->node_count; i-- > 0;) {
        double *radiance = b->node_radiance + ((size_t)i * n + j) * 3;
        double *centroid = b->node_centroid + ((size_t)i * n + j) * 9;
        const double *center = sf->node_center + 3 * (size_t)i;
        if (nodes[i].left == 0) {
            uint32_t face = s->patches.faces[pr->first_face + nodes[i].first];
            take_unshot(run, patch, face, frame, radiance);
            for (int c = 0; c < 3; c++) {
                power[c] += sf->node_area[i] * face_open_share(&s->topology, face, frame) * fabs(radiance[c]);
                memcpy(centroid + 3 * c, center, 3 * sizeof *centroid);
            }
            continue;
        }
        uint32_t a = nodes[i].left;
        const double *ra = b->node_radiance + ((size_t)a * n + j) * 3, *rb = ra + 3 * (size_t)n;
        const double *ca = b->node_centroid + ((size_t)a * n + j) * 9, *cb = ca + 9 * (size_t)n;
        double area = sf->node_area[i];
        for (int c = 0; c < 3; c++) {
            radiance[c] = area > 0 ? (sf->node_area[a] * ra[c] + sf->node_area[a + 1] * rb[c]) / area : 0;
            double wa = sf->node_area[a] * fabs(ra[c]), wb = sf->node_area[a + 1] * fabs(rb[c]);
            for (int k = 0; k < 3; k++)
                centroid[3 * c + k] = wa + wb > 0 ? (wa * ca[3 * c + k] + wb * cb[3 * c + k]) / (wa + wb) : center[k];
        }
    }
}

void shoot_patch(solve_run *run, uint32_t patch, const uint32_t *frames, uint32_t frame_count)
{
    solver *s = run->s;
    const topology *t = &s->topology;
    shot_buffers *b = &s->shot;
    const mesh *m = &t->scene_meshes[s->patches.patches[patch].mesh];
    /* Only the process owning the patch holds its unshot radiance (§13a): it finds the frames, takes
     * the radiance and sends both. */
    uint32_t owner = work_share_patch_owner(&s->share, patch), n = 0;
    bool mine = owner == s->share.rank;
    for (uint32_t i = 0; mine && i < frame_count; i++)
        if (mesh_present(m, frames[i]) && s->state.patch_power[patch_row(&s->share, patch) * t->frames + frames[i]] > 0)
            b->active_frames[n++] = frames[i];
    work_share_broadcast(&s->share, &n, sizeof n, owner);
    work_share_broadcast(&s->share, b->active_frames, n * sizeof *b->active_frames, owner);
    if (n == 0)
        return;
    shot sh = {.patch = patch, .shooter_static = m->info.is_static, .unshadowed = m->desc.shoots_unshadowed,
               .active_count = n, .node_radiance = b->node_radiance, .node_centroid = b->node_centroid,
               .opening = run->settings.opening};
    for (uint32_t j = 0; j < n; j++) {
        shooter_frame *sf = &b->shooter[sh.shooter_static ? 0 : j];
        if (!sh.shooter_static || j == 0)
            shooter_prepare(t, &s->patches, &s->state, patch, b->active_frames[j], sf);
        if (mine)
            take_patch_unshot(run, patch, j, n, sf);
    }
    /* In a simultaneous solve a static pair is traced in every frame the patch has shot into so far
     * or shoots into now, whatever this shot's frames are: the cut and its values are then the same
     * in every shot until the patch shoots into a new frame, so one kept record serves them all
     * (§10b). Per frame, each frame alone. */
    if (run->settings.mode == ANIMRAD_MODE_SIMULTANEOUS) {
        uint64_t *shot_into = s->state.patch_frames + patch * frame_mask_words(t->frames);
        frame_mask_add_list(shot_into, b->active_frames, n);
        for (uint32_t f = 0; f < t->frames; f++)
            if (frame_in_mask(shot_into, f))
                b->link_frames[sh.link_frame_count++] = f;
        sh.link_frames = b->link_frames;
    }
    size_t nodes = s->patches.patches[patch].node_count;
    work_share_broadcast(&s->share, b->node_radiance, nodes * n * 3 * sizeof *b->node_radiance, owner);
    work_share_broadcast(&s->share, b->node_centroid, nodes * n * 9 * sizeof *b->node_centroid, owner);
    work_share_broadcast(&s->share, b->shot_power, (size_t)n * 3 * sizeof *b->shot_power, owner);
    run_shot(run, &sh);
}

void shoot_light(solve_run *run, const light *l)
{
    shot_buffers *b = &run->s->shot;
    uint32_t n = 0, count = animrad_light_directions(&l->desc);
    for (uint32_t f = 0; f < run->s->topology.frames; f++) {
        /* A frame is shot where any direction gives light; its radiance is their sum (a set's
         * gather reads each direction's own). */
        const float *intensity = l->intensity + (l->desc.intensity_per_frame ? 3 * (size_t)f * count : 0);
        double total[3] = {0, 0, 0};
        for (uint32_t k = 0; k < count; k++)
            for (int c = 0; c < 3; c++)
                total[c] += intensity[3 * (size_t)k + c];
        if (total[0] > 0 || total[1] > 0 || total[2] > 0) {
            for (int c = 0; c < 3; c++)
                b->shot_radiance[3 * n + c] = total[c];
            b->active_frames[n++] = f;
        }
    }
    if (n == 0)
        return;
    shot sh = {.patch = UINT32_MAX, .light = l, .shooter_static = !l->desc.transform_per_frame,
               .unshadowed = l->desc.casts_no_shadows, .active_count = n, .radiance = b->shot_radiance};
    run_shot(run, &sh);
    run->scene->stats.light_shots++;
}

void refresh_residuals(solve_run *run)
{
    solver *s = run->s;
    const topology *t = &s->topology;
    shot_buffers *b = &s->shot;
    for (uint32_t f = 0; f < t->frames; f++)
        b->active_frames[f] = f;
    size_t receivers = share_receiver_count(&s->share, t), faces = share_face_count(&s->share, t);
    memset(b->contrib, 0, receivers * t->frames * 3 * sizeof *b->contrib);
    memset(b->face_energy, 0, faces * t->frames * 3 * sizeof *b->face_energy);
    memset(b->face_uniform, 0, faces * sizeof *b->face_uniform);
    for (uint32_t f = 0; f < t->frames; f++)
        b->scale[f] = 1;
    shot sh = {.patch = UINT32_MAX, .active_count = t->frames, .active_frames = b->active_frames,
               .share = &s->share};
    transfer(t, &s->patches, &sh, b, &s->state, &s->components, &s->share, run->thread_count, true, false);
}
