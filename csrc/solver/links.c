/*
 * Link once, shoot many (docs/ALGORITHM.md §10b): a receiver's cut of a patch and the visible form
 * factors of its nodes depend on geometry alone, so they are kept from the patch's first shot and
 * every later shot of it is arithmetic on them, without rays (the links of Hanrahan, Salzman &
 * Aupperle 1991, here one level of them: patch nodes to receivers). A shot made from kept links is
 * bitwise the one traced again: the budget changes time and memory, never a value.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver.h"

bool links_init(link_store *store, uint32_t patch_count, uint32_t frames, uint64_t budget)
{
    memset(store, 0, sizeof *store);
    store->mask_words = (uint32_t)frame_mask_words(frames); /* frames < 2^32 */
    store->budget = budget > SIZE_MAX ? SIZE_MAX : (size_t)budget;
    if (budget == 0 || patch_count == 0)
        return true;
    store->patches = calloc(patch_count, sizeof *store->patches);
    if (!store->patches)
        return false;
    store->patch_count = patch_count;
    return true;
}

void link_list_free(link_list *list)
{
    free(list->records);
    free(list->entries);
    free(list->pool);
    memset(list, 0, sizeof *list);
}

void links_free(link_store *store)
{
    for (uint32_t p = 0; store->patches && p < store->patch_count; p++) {
        patch_links *pl = &store->patches[p];
        link_list_free(&pl->static_list);
        link_list_free(&pl->frame_list);
        free(pl->static_frames);
        free(pl->frames_built);
    }
    free(store->patches);
    memset(store, 0, sizeof *store);
}

patch_links *links_of(link_store *store, uint32_t patch)
{
    if (!store->patches)
        return NULL;
    patch_links *pl = &store->patches[patch];
    bool any = pl->static_frames || pl->frames_built;
    return any || !store->full ? pl : NULL;
}

bool links_static_kept(const link_store *store, const patch_links *pl, const shot *sh)
{
    return pl->static_frames && memcmp(pl->static_frames, sh->link_mask, store->mask_words * sizeof *sh->link_mask) == 0;
}

bool links_frame_kept(const patch_links *pl, uint32_t frame)
{
    return pl->frames_built && frame_in_mask(pl->frames_built, frame);
}

/* Grows *array to hold at least `needed` items of `size` bytes, doubling (a thread's pending list,
 * refilled every shot) or to exactly that (a patch's kept list, which grows only when a frame's
 * records are added); false when out of memory. */
static bool reserve(void **array, size_t *capacity, size_t needed, size_t size, bool exact)
{
    if (needed <= *capacity)
        return true;
    size_t grown = exact ? needed : *capacity ? *capacity : 64;
    while (grown < needed)
        grown *= 2;
    void *bigger = grown <= SIZE_MAX / size ? realloc(*array, grown * size) : NULL;
    if (!bigger)
        return false;
    *array = bigger;
    *capacity = grown;
    return true;
}

size_t link_run_capacity(uint32_t frames)
{
    return 1 + (size_t)link_code_words(frames) + frames;
}

void link_run_encode(float full, const float *values, const uint32_t *frame_numbers, uint32_t count,
                     uint32_t frames, uint32_t *run)
{
    uint32_t *codes = run + 1, code_words = link_code_words(frames);
    memcpy(run, &full, sizeof full);
    memset(codes, 0, code_words * sizeof *codes);
    /* Bit patterns compared: only what reads back the same takes no word. */
    for (uint32_t j = 0; j < count; j++) {
        uint32_t code = memcmp(&values[j], &full, sizeof full) == 0 ? LINK_CODE_SEEN
                        : values[j] == 0.0f && !signbit(values[j]) ? LINK_CODE_HIDDEN
                                                                    : LINK_CODE_OWN;
        codes[frame_numbers[j] >> 4] |= code << 2 * (frame_numbers[j] & 15);
    }
    link_run_reader places = link_run_reader_init(run, frames);
    for (uint32_t j = 0; j < count; j++) {
        uint32_t frame = frame_numbers[j];
        if ((codes[frame >> 4] >> 2 * (frame & 15) & 3) == LINK_CODE_OWN)
            memcpy(codes + code_words + link_run_own_index(&places, frame), &values[j], sizeof values[j]);
    }
}

static size_t run_words(const uint32_t *run, uint32_t frames)
{
    size_t words = 1 + (size_t)link_code_words(frames);
    for (uint32_t w = 0; w < link_code_words(frames); w++)
        words += link_own_count(run[1 + w]);
    return words;
}

static size_t pool_words(const link_record *rec, const link_entry *entries, const uint32_t *pool, uint32_t frames)
{
    size_t words = 0;
    for (uint32_t k = 0; k < rec->count; k++)
        words += entries[k].node & LINK_PER_FRAME ? run_words(pool + entries[k].value.pool, frames) : 0;
    return words;
}

/* Copies a record, its entries and its pool runs into room reserved for them. */
static void append_record(link_list *list, const link_record *rec, const link_entry *entries, const uint32_t *pool,
                          uint32_t frames)
{
    link_record *kept = &list->records[list->record_count++];
    *kept = *rec;
    kept->first = (uint32_t)list->entry_count;
    for (uint32_t k = 0; k < rec->count; k++) {
        link_entry e = entries[k];
        if (e.node & LINK_PER_FRAME) {
            size_t words = run_words(pool + e.value.pool, frames);
            memcpy(list->pool + list->pool_count, pool + e.value.pool, words * sizeof *pool);
            e.value.pool = (uint32_t)list->pool_count;
            list->pool_count += words;
        }
        list->entries[list->entry_count++] = e;
    }
}

/* Reserves room for records, entries and pool values more (exactly, or by doubling); false when out
 * of memory or past the 32-bit indices. */
static bool reserve_list(link_list *list, size_t records, size_t entries, size_t pool, bool exact)
{
    return list->entry_count + entries <= UINT32_MAX && list->pool_count + pool <= UINT32_MAX &&
           reserve((void **)&list->records, &list->record_capacity, list->record_count + records,
                   sizeof *list->records, exact) &&
           reserve((void **)&list->entries, &list->entry_capacity, list->entry_count + entries,
                   sizeof *list->entries, exact) &&
           reserve((void **)&list->pool, &list->pool_capacity, list->pool_count + pool, sizeof *list->pool, exact);
}

void link_list_append(link_list *list, const link_record *rec, const link_entry *entries, const uint32_t *pool,
                      uint32_t frames)
{
    if (rec->count == 0) /* a record of no node adds nothing: the pair reads 0 when kept */
        return;
    if (list->failed || !reserve_list(list, 1, rec->count, pool_words(rec, entries, pool, frames), false)) {
        list->failed = true;
        return;
    }
    append_record(list, rec, entries, pool, frames);
}

static size_t list_bytes(const link_list *list)
{
    return list->record_capacity * sizeof *list->records + list->entry_capacity * sizeof *list->entries +
           list->pool_capacity * sizeof *list->pool;
}

/* Appends src's records of every frame (all_frames) or of one frame to dst, with their entries and
 * pool runs; false when out of memory (dst unchanged but for capacity). */
static bool append_list(link_list *dst, const link_list *src, bool all_frames, uint32_t frames)
{
    size_t records = 0, entries = 0, pool = 0;
    for (size_t i = 0; i < src->record_count; i++) {
        const link_record *rec = &src->records[i];
        if ((rec->frame == LINK_ALL_FRAMES) != all_frames)
            continue;
        records++;
        entries += rec->count;
        pool += pool_words(rec, src->entries + rec->first, src->pool, frames);
    }
    if (records == 0)
        return true;
    if (!reserve_list(dst, records, entries, pool, true))
        return false;
    for (size_t i = 0; i < src->record_count; i++)
        if ((src->records[i].frame == LINK_ALL_FRAMES) == all_frames)
            append_record(dst, &src->records[i], src->entries + src->records[i].first, src->pool, frames);
    return true;
}

void links_keep(link_store *store, patch_links *pl, thread_state *ts, uint32_t threads, const shot *sh,
                uint32_t frames)
{
    bool ok = !store->full, traced_static = !links_static_kept(store, pl, sh);
    for (uint32_t k = 0; k < threads; k++)
        ok = ok && !ts[k].pending.failed;
    /* Static records traced in other frames than now are replaced (the patch shot into new frames). */
    link_list fresh = {0};
    size_t before = list_bytes(&pl->static_list) + list_bytes(&pl->frame_list);
    size_t records = pl->frame_list.record_count, entries = pl->frame_list.entry_count;
    size_t pool = pl->frame_list.pool_count;
    for (uint32_t k = 0; ok && k < threads; k++)
        ok = append_list(traced_static ? &fresh : &pl->static_list, &ts[k].pending, true, frames) &&
             append_list(&pl->frame_list, &ts[k].pending, false, frames);
    if (ok && !pl->frames_built)
        ok = (pl->frames_built = calloc(store->mask_words, sizeof *pl->frames_built)) != NULL;
    if (ok && traced_static && !pl->static_frames)
        ok = (pl->static_frames = calloc(store->mask_words, sizeof *pl->static_frames)) != NULL;
    size_t after = (traced_static ? list_bytes(&fresh) : list_bytes(&pl->static_list)) + list_bytes(&pl->frame_list);
    if (ok && store->bytes - before + after > store->budget)
        ok = false;
    for (uint32_t k = 0; k < threads; k++) {
        ts[k].pending.record_count = ts[k].pending.entry_count = ts[k].pending.pool_count = 0;
        ts[k].pending.failed = false;
    }
    if (ok) {
        if (traced_static) {
            link_list_free(&pl->static_list);
            pl->static_list = fresh;
            memcpy(pl->static_frames, sh->link_mask, store->mask_words * sizeof *pl->static_frames);
        }
        frame_mask_add_list(pl->frames_built, sh->active_frames, sh->active_count);
    } else {
        /* What is kept stays complete for what it claims: this shot's records all go. */
        link_list_free(&fresh);
        pl->frame_list.record_count = records;
        pl->frame_list.entry_count = entries;
        pl->frame_list.pool_count = pool;
        store->full = true;
    }
    store->bytes = store->bytes - before + list_bytes(&pl->static_list) + list_bytes(&pl->frame_list);
}
