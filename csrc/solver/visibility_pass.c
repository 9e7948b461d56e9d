/*
 * Pass 2 of a shot (docs/ALGORITHM.md §8, §10a): the radiance each receiver gathers from the shot,
 * its form factor times the visible fraction of its rays times the shot's radiance. The rays from a
 * receiver to the shooter's samples are weighted by the disk approximation (Wallace, Elmquist &
 * Haines 1989); a static pair is traced once for all frames with a frame mask, any other pair
 * frame by frame. A receiver near a patch takes it face by face (hierarchy.c).
 */
#include <omp.h>
#include <string.h>

#include "formfactor.h"
#include "solver.h"

/* Traces weighted rays from origin to targets in the given frames; adds each ray's weight to
 * visible[j] for every frame slot j (frame_numbers[j] its frame) in which it gets through, and,
 * when sample_visible is given, records per target k and slot j whether it did. */
static void trace_weighted(const topology *t, thread_state *own, const float origin[3], const float *targets,
                           const double *weights, uint32_t count, const uint64_t *frames, uint32_t n,
                           const uint32_t *frame_numbers, double *visible, uint8_t *sample_visible)
{
    uint32_t words = own->query.mask_words;
    float packet[VISIBILITY_PACKET][3];
    uint32_t packet_target[VISIBILITY_PACKET];
    double everywhere = 0;
    for (uint32_t j = 0; j < n; j++)
        visible[j] = 0;
    if (sample_visible)
        memset(sample_visible, 0, (size_t)count * n);
    uint32_t k = 0;
    while (k < count) {
        uint32_t in_packet = 0;
        for (; k < count && in_packet < VISIBILITY_PACKET; k++) {
            if (!(weights[k] > 0))
                continue;
            memcpy(packet[in_packet], targets + 3 * (size_t)k, sizeof packet[0]);
            packet_target[in_packet++] = k;
        }
        if (in_packet == 0)
            break;
        visibility_trace(t->vis, &own->query, origin, (const float(*)[3])packet, in_packet, frames);
        for (uint32_t i = 0; i < in_packet; i++) {
            const uint64_t *mask = own->query.masks + (size_t)i * words;
            uint32_t target = packet_target[i];
            if (memcmp(mask, frames, words * sizeof *mask) == 0) {
                everywhere += weights[target];
                if (sample_visible)
                    memset(sample_visible + (size_t)target * n, 1, n);
                continue;
            }
            for (uint32_t j = 0; j < n; j++)
                if (mask[frame_numbers[j] >> 6] >> (frame_numbers[j] & 63) & 1) {
                    visible[j] += weights[target];
                    if (sample_visible)
                        sample_visible[(size_t)target * n + j] = 1;
                }
        }
    }
    for (uint32_t j = 0; j < n; j++)
        visible[j] += everywhere;
}

/* The visibility weights of one receiver towards a face shooter in one frame; returns their sum. */
static double sample_weights(uint32_t samples, const shooter_frame *sf, const double p[3], const double n[3],
                             double *weights)
{
    double total = 0, sample_area = sf->area / samples;
    for (uint32_t k = 0; k < samples; k++) {
        weights[k] = ff_disk_sample(p, n, sf->points + 3 * (size_t)k, sf->normals + 3 * (size_t)k, sample_area);
        total += weights[k];
    }
    return total;
}

static void set_single_frame(thread_state *own, uint32_t frame)
{
    memset(own->single_frame, 0, own->query.mask_words * sizeof *own->single_frame);
    own->single_frame[frame >> 6] = (uint64_t)1 << (frame & 63);
}

/* The radiance receiver r gathers in active frame j (in all active frames when `once`). */
static void receiver_gather(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh,
                            const shot_buffers *b, thread_state *own, uint32_t r, uint32_t j, bool once)
{
    uint32_t n = sh->active_count, frame = sh->active_frames[j];
    size_t slot = receiver_slot(t, r, frame);
    const double *p = t->receiver_point + 3 * slot, *normal = t->receiver_normal + 3 * slot;
    double offset = t->receiver_offset[slot], factor = b->unoccluded[(size_t)r * n + j];
    double start[3] = {p[0] + offset * normal[0], p[1] + offset * normal[1], p[2] + offset * normal[2]};
    float origin[3];
    visibility_local_point(t->vis, start, origin);
    const uint64_t *frames = sh->frames;
    uint32_t frame_count = n, first = 0;
    const uint32_t *frame_numbers = sh->active_frames;
    if (!once) {
        set_single_frame(own, frame);
        frames = own->single_frame;
        frame_count = 1;
        frame_numbers = &sh->active_frames[j];
        first = j;
    }
    double *contrib = b->contrib + ((size_t)r * n + first) * 3;
    memset(contrib, 0, (size_t)frame_count * 3 * sizeof *contrib);
    double total;
    const float *targets;
    uint32_t target_count, cut = 0;
    const shooter_frame *sf = sh->patch != UINT32_MAX ? &b->shooter[sh->shooter_static ? 0 : j] : NULL;
    if (sf) {
        total = sample_weights(st->samples, sf, p, normal, own->weights);
        targets = sf->targets;
        target_count = st->samples;
        if (total > 0 && hierarchy_needed(ps, sh, sf, p, normal)) {
            uint32_t geo = sh->shooter_static ? 0 : frame;
            cut = hierarchy_cut(t, ps, sh, sf, geo, p, normal, factor, own);
        }
    } else {
        double target[3];
        light_factor(sh->light, frame, p, normal, t->sun_distance, target);
        visibility_local_point(t->vis, target, own->targets);
        own->weights[0] = total = 1;
        targets = own->targets;
        target_count = 1;
    }
    if (!(total > 0))
        return;
    trace_weighted(t, own, origin, targets, own->weights, target_count, frames, frame_count, frame_numbers,
                   own->visible, cut ? own->sample_visible : NULL);
    for (uint32_t i = 0; i < frame_count; i++) {
        double *out = contrib + 3 * (size_t)i;
        if (cut) {
            hierarchy_deliver(ps, st, sh, sf, own, p, normal, cut, frame_count, i, first + i, out);
            continue;
        }
        double seen = factor * (own->visible[i] / total), dipole[3] = {1, 1, 1};
        if (sf && ps->patches[sh->patch].node_count > 1)
            hierarchy_dipole(sh, sf, 0, first + i, p, normal, dipole);
        for (int c = 0; c < 3; c++)
            out[c] = seen * sh->radiance[3 * (size_t)(first + i) + c] * dipole[c];
    }
}

void visibility_pass(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh, shot_buffers *b,
                     thread_state *ts, uint32_t threads)
{
    uint32_t n = sh->active_count;
#pragma omp parallel for schedule(dynamic, 32) num_threads(threads) if (t->receiver_count >= PARALLEL_MINIMUM)
    for (uint32_t r = 0; r < t->receiver_count; r++) {
        thread_state *own = &ts[omp_get_thread_num()];
        const double *unoccluded = b->unoccluded + (size_t)r * n;
        bool once = t->receiver_static[r] && sh->shooter_static;
        /* Static pair: one ray set for all frames. Otherwise one per frame. */
        for (uint32_t j = 0; j < (once ? 1 : n); j++) {
            if (unoccluded[j] > 0)
                receiver_gather(t, ps, st, sh, b, own, r, j, once);
            else
                memset(b->contrib + ((size_t)r * n + j) * 3, 0, (once ? n : 1) * 3 * sizeof *b->contrib);
        }
    }
}
