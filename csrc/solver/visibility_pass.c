/*
 * Pass 2 of a shot (docs/ALGORITHM.md §8, §10a): the radiance each receiver gathers from the shot,
 * its form factor times the visible fraction of its rays times the shot's radiance, node by node of
 * the patch where the receiver is near it (hierarchy.c). The rays from a receiver to the shooter's
 * samples are weighted by the disk approximation (Wallace, Elmquist & Haines 1989); a static pair
 * is traced once for all frames with a frame mask, any other pair frame by frame.
 */
#include <omp.h>
#include <string.h>

#include "solver.h"

void trace_rays(const topology *t, thread_state *own, const receiver_rays *rr, const float *targets,
                const uint32_t *ray_target, uint32_t first_ray, uint32_t ray_count, uint32_t group_size)
{
    uint32_t words = own->query.mask_words, n = rr->frame_count, end = first_ray + ray_count;
    float packet[VISIBILITY_PACKET][3];
    uint32_t packet_ray[VISIBILITY_PACKET];
    memset(own->visible + (size_t)(first_ray / group_size) * n, 0,
           (size_t)((ray_count + group_size - 1) / group_size) * n * sizeof *own->visible);
    if (rr->unshadowed) {
        for (uint32_t ray = first_ray; ray < end; ray++)
            for (uint32_t j = 0; j < n && own->weights[ray] > 0; j++)
                own->visible[(size_t)(ray / group_size) * n + j] += own->weights[ray];
        return;
    }
    uint32_t k = first_ray;
    while (k < end) {
        uint32_t in_packet = 0;
        for (; k < end && in_packet < VISIBILITY_PACKET; k++) {
            if (!(own->weights[k] > 0))
                continue;
            memcpy(packet[in_packet], targets + 3 * (size_t)(ray_target ? ray_target[k] : k), sizeof packet[0]);
            packet_ray[in_packet++] = k;
        }
        if (in_packet == 0)
            break;
        visibility_trace(t->vis, &own->query, rr->origin, (const float(*)[3])packet, in_packet, rr->frames);
        for (uint32_t i = 0; i < in_packet; i++) {
            const uint64_t *mask = own->query.masks + (size_t)i * words;
            uint32_t ray = packet_ray[i];
            double *group = own->visible + (size_t)(ray / group_size) * n;
            double weight = own->weights[ray];
            /* Each slot adds its rays in ray order, whichever branch: the same sums. */
            if (memcmp(mask, rr->frames, words * sizeof *mask) == 0) {
                for (uint32_t j = 0; j < n; j++)
                    group[j] += weight;
                continue;
            }
            for (uint32_t w = 0; w < words && n > 1; w++)
                for (uint64_t bits = mask[w]; bits; bits &= bits - 1)
                    group[rr->frame_slot[64 * w + (uint32_t)__builtin_ctzll(bits)]] += weight;
        }
    }
}

/* What a receiver gathers from a distant set in each of its frames: one ray per direction above
 * its horizon, each that gets through adding cos(theta) / pi times the direction's intensity in
 * the frame, summed in direction order (deterministic). */
static void distant_set_gather(const topology *t, const light *l, thread_state *own, const receiver_rays *rr,
                               double *contrib)
{
    uint32_t count = l->desc.direction_count, n = rr->frame_count;
    for (uint32_t k = 0; k < count; k++) {
        const float *dir = l->direction + 3 * (size_t)k;
        double cosine = -(rr->normal[0] * dir[0] + rr->normal[1] * dir[1] + rr->normal[2] * dir[2]);
        own->weights[k] = cosine > 0 ? cosine / ANIMRAD_PI : 0;
        if (cosine > 0) {
            double target[3];
            for (int a = 0; a < 3; a++)
                target[a] = rr->point[a] - t->sun_distance * dir[a];
            visibility_local_point(t->vis, target, own->targets + 3 * (size_t)k);
        }
    }
    trace_rays(t, own, rr, own->targets, NULL, 0, count, 1);
    for (uint32_t i = 0; i < n; i++) {
        size_t frame = rr->frame_numbers[i];
        const float *intensity = l->intensity + (l->desc.intensity_per_frame ? frame * count * 3 : 0);
        double sum[3] = {0, 0, 0};
        for (uint32_t k = 0; k < count; k++) {
            double seen = own->visible[(size_t)k * n + i];
            for (int c = 0; c < 3 && seen > 0; c++)
                sum[c] += seen * intensity[3 * (size_t)k + c];
        }
        memcpy(contrib + 3 * (size_t)i, sum, sizeof sum);
    }
}

/* The radiance receiver r gathers in active frame j (in all active frames when `once`); a patch's
 * record of it goes to own->pending when `keep`. */
static void receiver_gather(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh,
                            shot_buffers *b, thread_state *own, uint32_t r, uint32_t j, bool once, bool keep)
{
    uint32_t n = sh->active_count, frame = sh->active_frames[j];
    size_t slot = receiver_slot(t, r, frame), row = receiver_row(sh->share, r);
    receiver_rays rr = {.point = t->receiver_point + 3 * slot, .normal = t->receiver_normal + 3 * slot,
                        .factor = b->unoccluded[row * n + j], .frames = sh->frames,
                        .frame_numbers = sh->active_frames, .frame_slot = sh->frame_slot, .frame_count = n,
                        .first = 0,
                        .unshadowed = sh->unshadowed};
    double offset = t->receiver_offset[slot], start[3];
    for (int a = 0; a < 3; a++)
        start[a] = rr.point[a] + offset * rr.normal[a];
    visibility_local_point(t->vis, start, rr.origin);
    if (!once) {
        set_single_frame(own, frame);
        rr.frames = own->single_frame;
        rr.frame_numbers = &sh->active_frames[j];
        rr.frame_count = 1;
        rr.first = j;
    }
    double *contrib = b->contrib + (row * n + rr.first) * 3;
    if (sh->patch != UINT32_MAX) {
        /* A static pair is traced in the link frames, which hold the active ones. */
        if (once) {
            rr.frames = sh->link_mask;
            rr.frame_numbers = sh->link_frames;
            rr.frame_slot = sh->link_slot;
            rr.frame_count = sh->link_frame_count;
        }
        const shooter_frame *sf = &b->shooter[sh->shooter_static ? 0 : j];
        uint32_t geo = sh->shooter_static || t->meshes[ps->patches[sh->patch].mesh].geo_frames == 1 ? 0 : frame;
        link_record rec = {.receiver = r, .frame = once ? LINK_ALL_FRAMES : frame};
        rec.count = hierarchy_link(t, ps, st, sh, sf, geo, &rr, own);
        hierarchy_apply(t, ps, sh, b, &rec, own->cut_entries, own->cut_pool);
        if (keep)
            link_list_append(&own->pending, &rec, own->cut_entries, own->cut_pool, t->frames);
        return;
    }
    if (sh->light->desc.type == ANIMRAD_LIGHT_DISTANT_SET) {
        distant_set_gather(t, sh->light, own, &rr, contrib);
        return;
    }
    double target[3];
    light_factor(sh->light, frame, rr.point, rr.normal, t->sun_distance, target);
    visibility_local_point(t->vis, target, own->targets);
    own->weights[0] = 1;
    trace_rays(t, own, &rr, own->targets, NULL, 0, 1, 1);
    for (uint32_t i = 0; i < rr.frame_count; i++)
        for (int c = 0; c < 3; c++)
            contrib[3 * i + c] = rr.factor * own->visible[i] * sh->radiance[3 * (size_t)(rr.first + i) + c];
}

void visibility_pass(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh, shot_buffers *b,
                     thread_state *ts, uint32_t threads, link_store *links)
{
    uint32_t n = sh->active_count;
    uint32_t count = share_receiver_count(sh->share, t);
    patch_links *pl = sh->patch != UINT32_MAX ? links_of(links, sh->patch) : NULL;
    bool keep = pl && !links->full, static_kept = pl && links_static_kept(links, pl, sh);
    size_t kept_static = static_kept ? pl->static_list.record_count : 0;
    size_t kept_frames = pl ? pl->frame_list.record_count : 0;
#pragma omp parallel for schedule(dynamic, 32) num_threads(threads) if (count >= PARALLEL_MINIMUM)
    for (uint32_t i = 0; i < count; i++) {
        uint32_t r = share_receiver(sh->share, i);
        thread_state *own = &ts[omp_get_thread_num()];
        size_t row = receiver_row(sh->share, r);
        const double *unoccluded = b->unoccluded + row * n;
        bool once = t->receiver_static[r] && sh->shooter_static;
        /* Static pair: one ray set for all frames. Otherwise one per frame. What the patch's kept
         * links hold is taken from them below. */
        for (uint32_t j = 0; j < (once ? 1 : n); j++) {
            bool kept = once ? static_kept : pl && links_frame_kept(pl, sh->active_frames[j]);
            if (unoccluded[j] > 0 && !kept)
                receiver_gather(t, ps, st, sh, b, own, r, j, once, keep);
            else
                memset(b->contrib + (row * n + j) * 3, 0, (once ? n : 1) * 3 * sizeof *b->contrib);
        }
    }
    if (!pl)
        return;
    links->linked_shots += kept_static + kept_frames > 0;
    const link_list *lists[2] = {&pl->static_list, &pl->frame_list};
    size_t counts[2] = {kept_static, kept_frames};
    for (int l = 0; l < 2; l++) {
        const link_list *list = lists[l];
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (counts[l] >= PARALLEL_MINIMUM)
        for (size_t k = 0; k < counts[l]; k++)
            hierarchy_apply(t, ps, sh, b, &list->records[k], list->entries + list->records[k].first, list->pool);
    }
    if (keep)
        links_keep(links, pl, ts, threads, sh, t->frames);
}
