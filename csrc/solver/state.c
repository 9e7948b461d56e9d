/*
 * The state of one solve (docs/ALGORITHM.md §5, §10, §11): allocated afresh at every solve, set to
 * the scene's emission, and kept after it for the results.
 */
#include <stdlib.h>
#include <string.h>

#include "solver.h"
#include "util.h"

#define ALLOCATE(field, count)                                       \
    if (!((field) = animrad_calloc((count), sizeof *(field)))) \
        return false;

/* Rows of the per-frame arrays: this process's receivers, faces and patches (§13a). */
static size_t receiver_rows(const work_share *w, const topology *t)
{
    return share_receiver_count(w, t) ? share_receiver_count(w, t) : 1;
}
static size_t face_rows(const work_share *w, const topology *t)
{
    return share_face_count(w, t) ? share_face_count(w, t) : 1;
}

static bool allocate_state(solve_state *st, const topology *t, const patch_set *ps, const work_share *w,
                           uint32_t samples)
{
    size_t frames = t->frames, chunks = ps->chunk_count;
    st->samples = samples;
    ALLOCATE(st->face_samples, (size_t)t->face_count * samples)
    ALLOCATE(st->gathered, receiver_rows(w, t) * frames * 3)
    ALLOCATE(st->unshot, face_rows(w, t) * frames * 3)
    ALLOCATE(st->patch_power, (size_t)(w->patch_end > w->patch_first ? w->patch_end - w->patch_first : 1) * frames)
    ALLOCATE(st->max_power, ps->count)
    ALLOCATE(st->patch_frames, ps->count * frame_mask_words(frames))
    ALLOCATE(st->residual, frames)
    ALLOCATE(st->initial, frames)
    ALLOCATE(st->unshot_sum, frames * 3)
    ALLOCATE(st->area_total, frames)
    ALLOCATE(st->rho_average, frames * 3)
    ALLOCATE(st->relative, frames)
    ALLOCATE(st->part_relative, frames)
    ALLOCATE(st->chunk_took, chunks)
    ALLOCATE(st->partial, chunks * frames * PARTIAL_SUMS)
    return true;
}

static bool allocate_components(components *c, const topology *t)
{
    size_t frames = t->frames, meshes = t->mesh_count;
    ALLOCATE(c->parent, meshes)
    ALLOCATE(c->mesh_unshot, meshes * frames * PARTIAL_SUMS)
    ALLOCATE(c->mesh_initial, meshes * frames)
    ALLOCATE(c->mesh_level, meshes * frames)
    ALLOCATE(c->mesh_reference, meshes * frames)
    ALLOCATE(c->mesh_area, meshes * frames * 4)
    ALLOCATE(c->mesh_ambient, meshes * frames * 3)
    ALLOCATE(c->scratch, meshes * (COMPONENT_SUMS + 1))
    ALLOCATE(c->weight, meshes)
    return true;
}

/* A moving shooter is prepared per active frame; a scene of static meshes needs one frame's. */
uint32_t shooter_frames(const topology *t)
{
    for (uint32_t i = 0; i < t->mesh_count; i++)
        if (!t->scene_meshes[i].info.is_static)
            return t->frames;
    return 1;
}

static bool allocate_shot_buffers(shot_buffers *b, const topology *t, const patch_set *ps, const work_share *w,
                                  uint32_t samples)
{
    size_t frames = t->frames, nodes = 2 * (size_t)ps->max_faces;
    ALLOCATE(b->unoccluded, receiver_rows(w, t) * frames)
    ALLOCATE(b->contrib, receiver_rows(w, t) * frames * 3)
    ALLOCATE(b->receiver_uniform, receiver_rows(w, t))
    ALLOCATE(b->face_energy, face_rows(w, t) * frames * 3)
    ALLOCATE(b->face_uniform, face_rows(w, t))
    ALLOCATE(b->active_frames, frames)
    ALLOCATE(b->frame_mask, frame_mask_words(frames))
    ALLOCATE(b->frame_slot, frames)
    ALLOCATE(b->link_frames, frames)
    ALLOCATE(b->link_mask, frame_mask_words(frames))
    ALLOCATE(b->link_slot, frames)
    ALLOCATE(b->shot_radiance, frames * 3)
    ALLOCATE(b->node_radiance, nodes * frames * 3)
    ALLOCATE(b->node_centroid, nodes * frames * 9)
    ALLOCATE(b->shot_power, frames * 3)
    ALLOCATE(b->scale, frames)
    ALLOCATE(b->chunk_reflected, (size_t)ps->chunk_count * frames * 3)
    b->shooter_frames = shooter_frames(t);
    ALLOCATE(b->shooter, b->shooter_frames)
    size_t points = (size_t)ps->max_faces * samples * 3;
    for (size_t f = 0; f < b->shooter_frames; f++) {
        shooter_frame *sf = &b->shooter[f];
        ALLOCATE(sf->loop_points, (size_t)ps->max_loop_vertices * 3)
        ALLOCATE(sf->node_center, nodes * 3)
        ALLOCATE(sf->node_radius, nodes)
        ALLOCATE(sf->node_area, nodes)
        ALLOCATE(sf->node_normal, nodes * 3)
        ALLOCATE(sf->points, points)
        ALLOCATE(sf->normals, points)
        ALLOCATE(sf->targets, points)
    }
    return true;
}

#undef ALLOCATE

/* Every face's unshot radiance is its emission where it is present (this process's faces); the
 * frames' and meshes' areas and average reflectances are summed for the ambient term (§12), over
 * every face in patch order. */
static void set_emission(solver *s)
{
    const topology *t = &s->topology;
    const patch_set *ps = &s->patches;
    solve_state *st = &s->state;
    size_t frames = t->frames;
    for (uint32_t q = 0; q < t->face_count; q++) {
        uint32_t face = ps->faces[q];
        const face_ref *fr = &t->faces[face];
        const mesh *m = &t->scene_meshes[fr->mesh];
        size_t row = face_row(&s->share, face);
        for (uint32_t f = 0; f < t->frames; f++) {
            const float *emission = mesh_emission(m, f);
            double area = fr->tri_count ? face_open_area(t, face, f) : 0;
            bool present = mesh_present(m, f) && area > 0;
            if (row != ANIMRAD_NO_ROW) {
                double *dl = st->unshot + (row * frames + f) * 3;
                for (int c = 0; c < 3; c++)
                    dl[c] = present && emission ? emission[3 * (size_t)fr->local + c] : 0;
            }
            if (!present)
                continue;
            double *mesh_area = s->components.mesh_area + ((size_t)fr->mesh * frames + f) * 4;
            st->area_total[f] += area;
            mesh_area[0] += area;
            for (int c = 0; c < 3; c++) {
                double reflected = area * mesh_reflectance(m, f)[3 * (size_t)fr->local + c];
                st->rho_average[3 * f + c] += reflected;
                mesh_area[1 + c] += reflected;
            }
        }
    }
    for (uint32_t f = 0; f < t->frames; f++)
        for (int c = 0; c < 3; c++)
            st->rho_average[3 * f + c] = st->area_total[f] > 0 ? st->rho_average[3 * f + c] / st->area_total[f] : 0;
}

bool solve_state_init(solver *s, uint32_t samples, uint32_t seed, bool ambient)
{
    solve_state_free(s);
    if (!allocate_state(&s->state, &s->topology, &s->patches, &s->share, samples) ||
        !allocate_components(&s->components, &s->topology) ||
        !allocate_shot_buffers(&s->shot, &s->topology, &s->patches, &s->share, samples))
        return false;
    s->state.ambient = ambient;
    samples_build(&s->topology, &s->patches, samples, seed, s->state.face_samples);
    components_reset(&s->components, s->topology.mesh_count);
    set_emission(s);
    return true;
}

void solve_state_free(solver *s)
{
    solve_state *st = &s->state;
    free(st->face_samples);
    free(st->gathered);
    free(st->result_row);
    free(st->unshot);
    free(st->patch_power);
    free(st->max_power);
    free(st->patch_frames);
    free(st->residual);
    free(st->initial);
    free(st->unshot_sum);
    free(st->area_total);
    free(st->rho_average);
    free(st->relative);
    free(st->part_relative);
    free(st->chunk_took);
    free(st->partial);
    memset(st, 0, sizeof *st);
    components *c = &s->components;
    free(c->parent);
    free(c->mesh_unshot);
    free(c->mesh_initial);
    free(c->mesh_level);
    free(c->mesh_reference);
    free(c->mesh_area);
    free(c->mesh_ambient);
    free(c->scratch);
    free(c->weight);
    memset(c, 0, sizeof *c);
    shot_buffers *b = &s->shot;
    for (uint32_t f = 0; b->shooter && f < b->shooter_frames; f++) {
        free(b->shooter[f].loop_points);
        free(b->shooter[f].node_center);
        free(b->shooter[f].node_radius);
        free(b->shooter[f].node_normal);
        free(b->shooter[f].node_area);
        free(b->shooter[f].points);
        free(b->shooter[f].normals);
        free(b->shooter[f].targets);
    }
    free(b->shooter);
    free(b->unoccluded);
    free(b->contrib);
    free(b->receiver_uniform);
    free(b->face_energy);
    free(b->face_uniform);
    free(b->active_frames);
    free(b->frame_mask);
    free(b->frame_slot);
    free(b->link_frames);
    free(b->link_mask);
    free(b->link_slot);
    free(b->shot_radiance);
    free(b->node_radiance);
    free(b->node_centroid);
    free(b->shot_power);
    free(b->chunk_reflected);
    free(b->scale);
    memset(b, 0, sizeof *b);
}
