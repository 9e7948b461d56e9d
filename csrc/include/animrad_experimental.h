/*
 * animrad_experimental.h — knobs and counters of libanimrad for its tests and benchmarks.
 *
 * UNSTABLE: unlike animrad.h, anything here may change or go in any release, minor or patch. The
 * conventions of animrad.h apply (result codes, messages, copies of inputs).
 */
#ifndef ANIMRAD_EXPERIMENTAL_H
#define ANIMRAD_EXPERIMENTAL_H

#include "animrad.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Initialise with animrad_experimental_options_init() (all off), then set fields. */
typedef struct animrad_experimental_options {
    uint32_t struct_size; /* sizeof(animrad_experimental_options), set by the init function */
    uint8_t overshoot;    /* shoot the ambient estimate too (overshooting) [off] */
    /* The hierarchical shot's opening ratio (docs/ALGORITHM.md §10a): a node of a shooting patch is
     * one source for a receiver when its radius is below opening * distance; nearer, it is taken
     * face by face. In (0, 1]; smaller is finer. [0 = ANIMRAD_DEFAULT_OPENING] */
    double opening;
    /* Replay: when nonzero length, shoot exactly these faces in this order (global face ids: see
     * animrad_face_id), ignoring max_shots and tolerance. Used to compare solves. */
    const uint64_t *shooter_sequence;
    uint64_t shooter_sequence_length;
} animrad_experimental_options;

#define ANIMRAD_DEFAULT_OPENING 0.15

/* Zeroes *experimental (all off) and sets its struct_size. */
ANIMRAD_API void animrad_experimental_options_init(animrad_experimental_options *experimental);

/* animrad_solve with experimental knobs: experimental may be NULL (none; animrad_solve is this
 * with NULL), otherwise its struct_size must be sizeof(animrad_experimental_options)
 * (ANIMRAD_ERROR_INVALID_ARGUMENT), and a shooter_sequence naming a face that does not exist is
 * ANIMRAD_ERROR_INVALID_ARGUMENT. */
ANIMRAD_API animrad_result animrad_solve_experimental(animrad_scene *scene, const animrad_options *options,
                                                      const animrad_experimental_options *experimental);

typedef struct animrad_experimental_stats {
    uint32_t struct_size;  /* sizeof(animrad_experimental_stats): set by the caller */
    uint64_t filter_calls; /* dynamic-geometry hits: a ray blocked in a frame by that frame's moving geometry
                            * (the name is from the mask filter the per-frame scenes replaced) */
} animrad_experimental_stats;

/* Copies the last solve's experimental counters; as animrad_get_stats (struct_size checked, after a
 * solve that returned ANIMRAD_OK or ANIMRAD_ERROR_CANCELLED). */
ANIMRAD_API animrad_result animrad_get_experimental_stats(animrad_scene *scene, animrad_experimental_stats *out_stats);

#ifdef __cplusplus
}
#endif

#endif /* ANIMRAD_EXPERIMENTAL_H */
