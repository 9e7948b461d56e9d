/*
 * The transfer of a shot and the residual (docs/ALGORITHM.md §10): receivers gather what the
 * visibility pass gave them, faces gain reflected unshot radiance from what they took, and each
 * frame's unshot power is summed in fixed chunks, in order, so it does not depend on the thread
 * count (§13) nor on which process owns a chunk (§13a).
 */
#include <math.h>
#include <omp.h>
#include <string.h>

#include "solver.h"

/* One patch's faces' share of the shot in every active frame, their powers summed into the
 * patch's and its chunk's partial sums. Returns whether any face took anything; *active_max is the
 * patch's largest unshot power over the active frames. */
static bool transfer_patch(const topology *t, const patch_set *ps, const shot *sh, const shot_buffers *b,
                           solve_state *st, const work_share *w, uint32_t patch, double *partial_of_chunk,
                           double *active_max)
{
    uint32_t n = sh->active_count, frames = t->frames;
    const patch_ref *pr = &ps->patches[patch];
    const mesh *m = &t->scene_meshes[pr->mesh];
    bool took = false;
    *active_max = 0;
    for (uint32_t j = 0; j < n; j++) {
        uint32_t frame = sh->active_frames[j];
        bool present = mesh_present(m, frame);
        const float *rho = patch_reflectance(t, ps, patch, frame);
        double power = 0, *partial = partial_of_chunk + (size_t)frame * PARTIAL_SUMS;
        for (uint32_t q = 0; q < pr->face_count; q++) {
            uint32_t face = ps->faces[pr->first_face + q];
            double area = t->faces[face].tri_count ? face_open_area(t, face, frame) : 0;
            size_t row = face_row(w, face);
            double *dl = st->unshot + (row * frames + frame) * 3;
            const double *energy = b->face_energy + (row * n + (b->face_uniform[row] ? 0 : j)) * 3;
            if (area > 0 && present && (energy[0] != 0 || energy[1] != 0 || energy[2] != 0)) {
                took = true;
                for (int c = 0; c < 3; c++) {
                    dl[c] += rho[c] * b->scale[j] * (energy[c] / area);
                    partial[4] += rho[c] * b->scale[j] * fabs(energy[c]);
                }
            }
            double face_power = unshot_power(dl, area);
            power += face_power;
            for (int c = 0; c < 3; c++)
                partial[1 + c] += dl[c] * area;
        }
        st->patch_power[patch_row(w, patch) * frames + frame] = power;
        *active_max = fmax(*active_max, power);
        partial[0] += power;
    }
    return took;
}

/* Each frame's residual and unshot sums, and each mesh's, from the chunks' partial sums in order;
 * each mesh's level grows by the power the shot gave it. */
static void reduce_residuals(const topology *t, const patch_set *ps, const shot *sh, solve_state *st, components *c)
{
    uint32_t frames = t->frames, chunks = ps->chunk_count;
    for (uint32_t j = 0; j < sh->active_count; j++) {
        uint32_t frame = sh->active_frames[j];
        double sums[PARTIAL_SUMS] = {0}, mesh_sums[PARTIAL_SUMS] = {0};
        for (uint32_t chunk = 0; chunk < chunks; chunk++) {
            const double *partial = st->partial + ((size_t)chunk * frames + frame) * PARTIAL_SUMS;
            uint32_t mesh_index = ps->patches[ps->chunk_first[chunk]].mesh;
            for (uint32_t k = 0; k < PARTIAL_SUMS; k++)
                mesh_sums[k] += partial[k];
            if (chunk + 1 == chunks || ps->patches[ps->chunk_first[chunk + 1]].mesh != mesh_index) {
                c->mesh_level[(size_t)mesh_index * frames + frame] += mesh_sums[4];
                for (uint32_t k = 0; k < PARTIAL_SUMS; k++) {
                    c->mesh_unshot[((size_t)mesh_index * frames + frame) * PARTIAL_SUMS + k] = mesh_sums[k];
                    sums[k] += mesh_sums[k];
                    mesh_sums[k] = 0;
                }
            }
        }
        st->residual[frame] = sums[0];
        for (int k = 0; k < 3; k++)
            st->unshot_sum[3 * frame + k] = sums[1 + k];
    }
}

/* monotone says that no unshot value of a patch other than the shooter decreased (no
 * overshooting), so its largest power over frames can only have grown in the active frames. */
void transfer(const topology *t, const patch_set *ps, const shot *sh, const shot_buffers *b, solve_state *st,
              components *c, work_share *w, uint32_t threads, bool update_max_power, bool monotone)
{
    uint32_t n = sh->active_count, frames = t->frames, receivers = share_receiver_count(w, t);
#pragma omp parallel for schedule(static) num_threads(threads) if (receivers >= PARALLEL_MINIMUM)
    for (uint32_t i = 0; i < receivers; i++) {
        uint32_t r = share_receiver(w, i);
        size_t row = receiver_row(w, r);
        const double *contrib = b->contrib + row * n * 3;
        for (uint32_t j = 0; j < n; j++) {
            double *g = st->gathered + (row * frames + sh->active_frames[j]) * 3;
            for (int k = 0; k < 3; k++)
                g[k] += b->scale[j] * contrib[3 * (size_t)j + k];
        }
    }
    uint32_t first_chunk = w->rank_chunk[w->rank], end_chunk = w->rank_chunk[w->rank + 1];
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) if (w->patch_end - w->patch_first >= PARALLEL_MINIMUM / 16)
    for (uint32_t chunk = first_chunk; chunk < end_chunk; chunk++) {
        double *partial = st->partial + (size_t)chunk * frames * PARTIAL_SUMS;
        bool took = false;
        for (uint32_t j = 0; j < n; j++)
            memset(partial + (size_t)sh->active_frames[j] * PARTIAL_SUMS, 0, PARTIAL_SUMS * sizeof(double));
        for (uint32_t patch = ps->chunk_first[chunk]; patch < ps->chunk_first[chunk + 1]; patch++) {
            double active_max;
            took = transfer_patch(t, ps, sh, b, st, w, patch, partial, &active_max) || took;
            if (!update_max_power)
                continue;
            if (monotone && patch != sh->patch) {
                st->max_power[patch] = fmax(st->max_power[patch], active_max);
                continue;
            }
            double largest = 0;
            for (uint32_t f = 0; f < frames; f++)
                largest = fmax(largest, st->patch_power[patch_row(w, patch) * frames + f]);
            st->max_power[patch] = largest;
        }
        st->chunk_took[chunk] = took;
    }
    work_share_chunk_sums(w, t, ps, st);
    reduce_residuals(t, ps, sh, st, c);
}
