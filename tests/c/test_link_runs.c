/* A link's per-frame values (csrc/solver/links.c, docs/ALGORITHM.md §10b) are stored as a run:
 * the node's unoccluded form factor F, a 2-bit code a frame, and the values that are neither 0 nor
 * F. A shot from kept links must read back every frame's value bit for bit, so: runs over 1 to 100
 * frames (one code word and several), values in every code (F, +0, and as their own -0, a
 * subnormal, F's neighbour and ordinary fractions), frames listed out of order and some left out
 * (they read 0), read in rising order and in a scattered one; and a run appended to a link list
 * takes exactly its words and reads back the same from there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver/solver.h"
#include "test_util.h"

static uint32_t bits(float value)
{
    uint32_t b;
    memcpy(&b, &value, sizeof b);
    return b;
}

/* The value frame f takes in pattern `seed` (frames with f % 5 == 4 are left out of the run). */
static float pattern_value(uint32_t f, uint32_t seed, float full)
{
    switch ((f * 7 + seed) % 6) {
    case 0: return full;
    case 1: return 0.0f;
    case 2: return -0.0f;
    case 3: return nextafterf(full, 0.0f);
    case 4: return f % 3 == 0 ? 1e-42f : full * (float)(f + 1) / 128.0f;
    default: return full;
    }
}

/* Reads every frame of the run and checks it against the expected bits. */
static void check_run(const uint32_t *run, uint32_t frames, const float *expected, const uint32_t *order)
{
    link_run_reader reader = link_run_reader_init(run, frames);
    for (uint32_t k = 0; k < frames; k++) {
        uint32_t f = order ? order[k] : k;
        CHECK(bits(link_run_value(&reader, f)) == bits(expected[f]));
    }
}

static void check_frames(uint32_t frames, uint32_t seed)
{
    const float full = 0.3125f + (float)seed / 1024.0f;
    float *values = calloc(frames, sizeof *values), *expected = calloc(frames, sizeof *expected);
    uint32_t *listed = calloc(frames, sizeof *listed), *order = calloc(frames, sizeof *order);
    uint32_t count = 0, own = 0;
    /* Listed from the last frame down: the encoder must not rely on the slots' order. */
    for (uint32_t k = frames; k-- > 0;) {
        expected[k] = 0.0f;
        if (k % 5 == 4)
            continue;
        values[count] = expected[k] = pattern_value(k, seed, full);
        listed[count++] = k;
        own += bits(expected[k]) != bits(full) && bits(expected[k]) != bits(0.0f);
    }
    uint32_t *run = calloc(link_run_capacity(frames), sizeof *run);
    link_run_encode(full, values, listed, count, frames, run);
    check_run(run, frames, expected, NULL);
    for (uint32_t k = 0; k < frames; k++)
        order[k] = (uint32_t)(((uint64_t)k * 37 + seed) % frames); /* scattered, a permutation when gcd = 1 */
    if (frames % 37 != 0)
        check_run(run, frames, expected, order);

    /* Appended to a list: exactly the run's words, read back the same from the list's pool. */
    link_list list = {0};
    link_record record = {.receiver = 7, .frame = LINK_ALL_FRAMES, .count = 2};
    link_entry entries[2] = {{.node = 3, .value.seen = full}, {.node = 5 | LINK_PER_FRAME, .value.pool = 0}};
    link_list_append(&list, &record, entries, run, frames);
    CHECK(!list.failed && list.record_count == 1 && list.entry_count == 2);
    CHECK(list.pool_count == 1 + link_code_words(frames) + own);
    CHECK(list.entries[1].node == (5 | LINK_PER_FRAME));
    check_run(list.pool + list.entries[1].value.pool, frames, expected, NULL);
    link_list_free(&list);
    free(run);
    free(values);
    free(expected);
    free(listed);
    free(order);
}

int main(void)
{
    const uint32_t frame_counts[] = {1, 2, 15, 16, 17, 40, 100};
    for (size_t i = 0; i < sizeof frame_counts / sizeof *frame_counts; i++)
        for (uint32_t seed = 0; seed < 6; seed++)
            check_frames(frame_counts[i], seed);

    /* A record of no node keeps nothing: the pair reads 0 when kept. */
    link_list list = {0};
    link_record empty = {.receiver = 1, .frame = 0, .count = 0};
    link_list_append(&list, &empty, NULL, NULL, 4);
    CHECK(!list.failed && list.record_count == 0 && list.entry_count == 0 && list.pool_count == 0);
    link_list_free(&list);
    return test_finish("test_link_runs");
}
