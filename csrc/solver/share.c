/*
 * A solve shared by several processes (docs/ALGORITHM.md §13a). Each process owns consecutive
 * reduction chunks (§10) and so their patches and faces; it computes the form factors and
 * visibility of every receiver its faces' corners use, and the transfer of its chunks. What crosses
 * between processes is what every process needs and only one has: the chunks' partial sums and
 * energy bound terms (summed everywhere in chunk order, as one process sums them), each process's
 * best shooter, the shooter's unshot radiance, and at the end each receiver's gathered light from
 * the process it belongs to, to process 0. So every value is computed by one process in the same
 * way, and the results do not depend on the number of processes. Each process keeps per-frame rows
 * only for its own faces and the receivers it traces.
 */
#include <stdlib.h>
#include <string.h>

#include "solver.h"
#include "util.h"

/* The process owning chunks from rank_chunk[k] on: the chunks cut where the passes' work
 * (patch_work) passes k / size of the scene's. */
static void split_chunks(work_share *w, const topology *t, const patch_set *ps)
{
    uint64_t total = 0, done = 0;
    for (uint32_t patch = 0; patch < ps->count; patch++)
        total += patch_work(t, ps, patch);
    uint32_t rank = 1;
    w->rank_chunk[0] = 0;
    for (uint32_t chunk = 0; chunk < ps->chunk_count; chunk++) {
        while (rank < w->size && done * w->size >= total * rank)
            w->rank_chunk[rank++] = chunk;
        for (uint32_t patch = ps->chunk_first[chunk]; patch < ps->chunk_first[chunk + 1]; patch++)
            done += patch_work(t, ps, patch);
    }
    while (rank <= w->size)
        w->rank_chunk[rank++] = ps->chunk_count;
}

/* The process a receiver's gathered light is read from: the owner of the first face through one of
 * its corners, rank 0 for a receiver no face uses. */
static uint32_t receiver_home(const topology *t, const uint32_t *face_rank, uint32_t r)
{
    const receiver_ref *rr = &t->receivers[r];
    const mesh_solver *ms = &t->meshes[rr->mesh];
    for (uint32_t k = 0; k < rr->corner_count; k++) {
        uint32_t face = ms->corner_face[t->receiver_corners[rr->first_corner + k]];
        if (face != UINT32_MAX)
            return face_rank[ms->first_face + face];
    }
    return 0;
}

bool work_share_build(work_share *w, const topology *t, const patch_set *ps, const animrad_distribution *d)
{
    memset(w, 0, sizeof *w);
    w->distribution = d && d->size > 1 ? d : NULL; /* one process alone exchanges nothing */
    w->size = d ? d->size : 1;
    w->rank = d ? d->rank : 0;
    w->rank_chunk = animrad_calloc((size_t)w->size + 1, sizeof *w->rank_chunk);
    w->rank_patch = animrad_calloc((size_t)w->size + 1, sizeof *w->rank_patch);
    w->scratch_first = animrad_calloc((size_t)w->size + 1, sizeof *w->scratch_first);
    w->rank_row = animrad_calloc((size_t)w->size + 1, sizeof *w->rank_row);
    if (!w->rank_chunk || !w->rank_patch || !w->scratch_first || !w->rank_row)
        return false;
    for (uint32_t k = 0; k <= w->size; k++)
        w->rank_row[k] = k;
    split_chunks(w, t, ps);
    for (uint32_t k = 0; k <= w->size; k++)
        w->rank_patch[k] = ps->chunk_first[w->rank_chunk[k]];
    w->patch_first = w->rank_patch[w->rank];
    w->patch_end = w->rank_patch[w->rank + 1];
    if (!w->distribution)
        return true;
    uint32_t *face_rank = animrad_calloc(t->face_count ? t->face_count : 1, sizeof *face_rank);
    uint8_t *traced = animrad_calloc(t->receiver_count ? t->receiver_count : 1, 1);
    w->receiver_home = animrad_calloc(t->receiver_count ? t->receiver_count : 1, sizeof *w->receiver_home);
    bool ok = face_rank && traced && w->receiver_home;
    for (uint32_t k = 0; ok && k < w->size; k++)
        for (uint32_t patch = w->rank_patch[k]; patch < w->rank_patch[k + 1]; patch++)
            for (uint32_t q = 0; q < ps->patches[patch].face_count; q++)
                face_rank[ps->faces[ps->patches[patch].first_face + q]] = k;
    for (uint32_t r = 0; ok && r < t->receiver_count; r++) {
        w->receiver_home[r] = receiver_home(t, face_rank, r);
        traced[r] = w->receiver_home[r] == w->rank;
    }
    uint32_t faces = 0;
    for (uint32_t patch = w->patch_first; ok && patch < w->patch_end; patch++)
        faces += ps->patches[patch].face_count;
    w->faces = ok ? animrad_calloc(faces ? faces : 1, sizeof *w->faces) : NULL;
    ok = ok && w->faces;
    for (uint32_t patch = w->patch_first; ok && patch < w->patch_end; patch++)
        for (uint32_t q = 0; q < ps->patches[patch].face_count; q++) {
            uint32_t face = ps->faces[ps->patches[patch].first_face + q];
            const face_ref *fr = &t->faces[face];
            const mesh_solver *ms = &t->meshes[fr->mesh];
            w->faces[w->face_count++] = face;
            for (uint32_t k = 0; k < fr->corner_count; k++) {
                uint32_t r = ms->corner_receiver[t->face_corners[fr->first_corner + k]];
                if (r != ANIMRAD_NO_RECEIVER)
                    traced[r] = 1;
            }
        }
    for (uint32_t r = 0; ok && r < t->receiver_count; r++)
        w->receiver_count += traced[r];
    w->receivers = ok ? animrad_calloc(w->receiver_count ? w->receiver_count : 1, sizeof *w->receivers) : NULL;
    ok = ok && w->receivers;
    w->receiver_row = ok ? animrad_calloc(t->receiver_count ? t->receiver_count : 1, sizeof *w->receiver_row) : NULL;
    w->face_row = ok ? animrad_calloc(t->face_count ? t->face_count : 1, sizeof *w->face_row) : NULL;
    ok = ok && w->receiver_row && w->face_row;
    for (uint32_t r = 0, i = 0; ok && r < t->receiver_count; r++) {
        w->receiver_row[r] = traced[r] ? i : ANIMRAD_NO_ROW;
        if (traced[r])
            w->receivers[i++] = r;
    }
    for (uint32_t face = 0; ok && face < t->face_count; face++)
        w->face_row[face] = ANIMRAD_NO_ROW;
    for (uint32_t i = 0; ok && i < w->face_count; i++)
        w->face_row[w->faces[i]] = i;
    /* The chunks' partial sums and flags, or the counters. */
    size_t largest = (size_t)ps->chunk_count * ((size_t)t->frames * PARTIAL_SUMS + 1);
    if (largest < (size_t)w->size * COUNTERS)
        largest = (size_t)w->size * COUNTERS;
    w->scratch = ok ? animrad_calloc(largest, sizeof *w->scratch) : NULL;
    ok = ok && w->scratch;
    free(face_rank);
    free(traced);
    return ok;
}

void work_share_free(work_share *w)
{
    free(w->rank_chunk);
    free(w->rank_patch);
    free(w->scratch_first);
    free(w->rank_row);
    free(w->receiver_home);
    free(w->receiver_row);
    free(w->face_row);
    free(w->faces);
    free(w->receivers);
    free(w->scratch);
    memset(w, 0, sizeof *w);
}

uint32_t work_share_patch_owner(const work_share *w, uint32_t patch)
{
    uint32_t rank = 0;
    while (rank + 1 < w->size && w->rank_patch[rank + 1] <= patch)
        rank++;
    return rank;
}

/* Every process's rows of `width` doubles each, its rows from rank_row[k] on, gathered in place. */
static void allgather_rows(work_share *w, double *data, const uint32_t *rank_row, size_t width)
{
    for (uint32_t k = 0; k <= w->size; k++)
        w->scratch_first[k] = rank_row[k] * width;
    w->distribution->allgather(w->distribution->user_data, data, w->scratch_first);
}

void work_share_best_shooter(work_share *w, uint32_t *best, double *best_power)
{
    if (!w->distribution)
        return;
    double *all = w->scratch;
    all[2 * (size_t)w->rank] = *best_power;
    all[2 * (size_t)w->rank + 1] = *best == UINT32_MAX ? -1.0 : (double)*best;
    allgather_rows(w, all, w->rank_row, 2);
    /* The serial scan is strict and goes up the patches, which the ranks own in order. */
    *best = UINT32_MAX;
    *best_power = 0;
    for (uint32_t k = 0; k < w->size; k++)
        if (all[2 * (size_t)k] > *best_power) {
            *best_power = all[2 * (size_t)k];
            *best = (uint32_t)all[2 * (size_t)k + 1];
        }
}

void work_share_broadcast(work_share *w, void *data, size_t bytes, uint32_t root)
{
    if (w->distribution && bytes > 0)
        w->distribution->broadcast(w->distribution->user_data, data, bytes, root);
}

void work_share_chunk_terms(work_share *w, double *terms, size_t width)
{
    if (w->distribution)
        allgather_rows(w, terms, w->rank_chunk, width);
}

void work_share_chunk_sums(work_share *w, const topology *t, const patch_set *ps, solve_state *st)
{
    if (!w->distribution)
        return;
    size_t width = (size_t)t->frames * PARTIAL_SUMS + 1;
    double *rows = w->scratch;
    for (uint32_t chunk = w->rank_chunk[w->rank]; chunk < w->rank_chunk[w->rank + 1]; chunk++) {
        memcpy(rows + chunk * width, st->partial + (size_t)chunk * t->frames * PARTIAL_SUMS,
               (width - 1) * sizeof *rows);
        rows[chunk * width + width - 1] = st->chunk_took[chunk];
    }
    allgather_rows(w, rows, w->rank_chunk, width);
    for (uint32_t chunk = 0; chunk < ps->chunk_count; chunk++) {
        memcpy(st->partial + (size_t)chunk * t->frames * PARTIAL_SUMS, rows + chunk * width,
               (width - 1) * sizeof *rows);
        st->chunk_took[chunk] = rows[chunk * width + width - 1] != 0;
    }
}

bool work_share_any(work_share *w, bool flag)
{
    if (!w->distribution)
        return flag;
    w->scratch[w->rank] = flag;
    allgather_rows(w, w->scratch, w->rank_row, 1);
    for (uint32_t k = 0; k < w->size; k++)
        flag = flag || w->scratch[k] != 0;
    return flag;
}

bool work_share_gathered(work_share *w, const topology *t, solve_state *st)
{
    if (!w->distribution)
        return true;
    size_t width = (size_t)t->frames * 3, total = width * t->receiver_count;
    bool root = w->rank == 0;
    double *packed = root ? animrad_calloc(total ? total : 1, sizeof *packed) : NULL;
    uint32_t *result_row = root ? animrad_calloc(t->receiver_count ? t->receiver_count : 1, sizeof *result_row) : NULL;
    /* Every process learns whether process 0 has the room before any sends. */
    if (work_share_any(w, root && !(packed && result_row))) {
        free(packed);
        free(result_row);
        return false;
    }
    size_t *part_first = w->scratch_first;
    memset(part_first, 0, ((size_t)w->size + 1) * sizeof *part_first);
    for (uint32_t r = 0; r < t->receiver_count; r++)
        part_first[w->receiver_home[r] + 1] += width;
    for (uint32_t k = 0; k < w->size; k++)
        part_first[k + 1] += part_first[k];
    /* This process's home receivers in receiver order, packed over its traced rows (a home
     * receiver is traced here, and its row is at or after its place in the packing). */
    size_t mine = 0;
    for (uint32_t r = 0; r < t->receiver_count; r++)
        if (w->receiver_home[r] == w->rank)
            memmove(st->gathered + width * mine++, st->gathered + width * receiver_row(w, r), width * sizeof *st->gathered);
    w->distribution->gather(w->distribution->user_data, st->gathered, mine * width, packed, part_first, 0);
    free(st->gathered);
    /* Process 0 keeps the gathered light as it arrived, by home process, and where each receiver is. */
    st->gathered = packed;
    st->result_row = result_row;
    for (uint32_t r = 0; root && r < t->receiver_count; r++) {
        result_row[r] = (uint32_t)(part_first[w->receiver_home[r]] / width);
        part_first[w->receiver_home[r]] += width;
    }
    return true;
}

uint64_t work_share_counters(work_share *w, uint64_t counters[COUNTERS])
{
    if (!w->distribution)
        return counters[0];
    const uint32_t count = COUNTERS;
    /* Doubles hold counts exactly up to 2^53. */
    for (uint32_t i = 0; i < count; i++)
        w->scratch[(size_t)w->rank * count + i] = (double)counters[i];
    allgather_rows(w, w->scratch, w->rank_row, count);
    uint64_t largest = 0;
    for (uint32_t i = 0; i < count; i++) {
        counters[i] = 0;
        for (uint32_t k = 0; k < w->size; k++) {
            uint64_t value = (uint64_t)w->scratch[(size_t)k * count + i];
            counters[i] += value;
            if (i == 0 && value > largest)
                largest = value;
        }
    }
    return largest;
}
