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

/* A solve shared by several processes, an MPI job for example (docs/ALGORITHM.md §13a). Every
 * process reads the same scene and calls animrad_solve_experimental with the same options and the
 * same size, each with its own rank. Each process traces and transfers for its own share of the
 * faces and receivers; the shooter order, the results, the residuals and the shot history come out
 * the same on every process and bitwise the same as one process's with the same options, whatever
 * the size. Each process keeps the per-frame state of its own share only; the results are
 * gathered on process 0, where the corner queries read them (elsewhere they return
 * ANIMRAD_ERROR_STATE). The statistics and the shot history are on every process; their counters
 * are the sums over the processes, their times each process's own.
 *
 * The library links no message-passing library: the caller supplies the exchanges below
 * (csrc/cli/processes_mpi.c wraps MPI_Allgatherv, MPI_Bcast and MPI_Gatherv). The library calls them on every
 * process in the same order, from the thread that called the solve; each returns once the exchange
 * is complete. An exchange cannot fail here: an MPI error ends the job by MPI's own handler. A
 * progress function asked to cancel on any process cancels the solve on all of them. */
typedef struct animrad_distribution {
    uint32_t rank, size; /* this process, of size processes: size >= 1, rank < size */
    void *user_data;     /* passed to both functions */
    /* In place: data holds part_first[size] doubles, process k's part from part_first[k] to
     * part_first[k + 1]; on return every process's data holds every part as its owner wrote it. */
    void (*allgather)(void *user_data, double *data, const size_t *part_first);
    /* Copies bytes bytes at data from process root to every other process's data. */
    void (*broadcast)(void *user_data, void *data, size_t bytes, uint32_t root);
    /* Every process sends count doubles at part; process root receives process k's into all from
     * part_first[k] on (part_first as for allgather; all is NULL on the other processes). */
    void (*gather)(void *user_data, const double *part, size_t count, double *all, const size_t *part_first,
                   uint32_t root);
} animrad_distribution;

#define ANIMRAD_MAX_PROCESSES 4096u

/* Initialise with animrad_experimental_options_init() (all off), then set fields. */
typedef struct animrad_experimental_options {
    uint32_t struct_size; /* sizeof(animrad_experimental_options), set by the init function */
    uint8_t overshoot;    /* shoot the ambient estimate too (overshooting) [off] */
    /* The hierarchical shot's opening ratio (docs/ALGORITHM.md §10a): a node of a shooting patch is
     * one source for a receiver when its radius is below opening * distance; nearer, it is taken
     * face by face. In (0, 1]; smaller is finer. [0 = ANIMRAD_DEFAULT_OPENING] */
    double opening;
    /* Replay: when nonzero length, shoot exactly these faces in this order (global face ids: see
     * animrad_face_id, and the sub-faces of animrad_shot_record), ignoring max_shots and tolerance.
     * Used to compare solves. */
    const uint64_t *shooter_sequence;
    uint64_t shooter_sequence_length;
    /* The processes sharing this solve; NULL: this process solves alone. Checked: size in
     * 1 .. ANIMRAD_MAX_PROCESSES, rank < size, every function set (ANIMRAD_ERROR_INVALID_ARGUMENT). */
    const animrad_distribution *distribution;
    /* Links (docs/ALGORITHM.md §10b): a simultaneous solve keeps what each receiver takes from a
     * patch (its cut of the patch and the visible form factors) from the patch's first shot, so
     * its later shots trace no rays. link_budget is the most bytes kept, per process
     * [0 = ANIMRAD_DEFAULT_LINK_SHARE of animrad_memory_budget()]; no_links keeps none [off].
     * Results do not depend on either: a shot made from kept links is bitwise the one traced. */
    uint64_t link_budget;
    uint8_t no_links;
    /* Nonzero: no face is split where a surface hangs just off it (docs/ALGORITHM.md §9b), so the
     * solve's elements are the scene's faces. An animation splits faces against its static surfaces
     * and a one-frame scene against all of its surfaces, so a frame equals its one-frame scene
     * replaying the same shooters exactly only with whole faces, or where no moving surface comes
     * near a face [off]. */
    uint8_t whole_faces;
    /* Nonzero: patches are coplanar faces only, as before curved clusters (docs/ALGORITHM.md §4):
     * a face of a curved surface shoots alone. For measuring what the clusters change [off]. */
    uint8_t flat_patches;
} animrad_experimental_options;

#define ANIMRAD_DEFAULT_OPENING 0.15
#define ANIMRAD_DEFAULT_LINK_SHARE 0.25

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
    uint64_t largest_process_rays; /* a shared solve: the most rays one process traced (rays, alone) */
    uint64_t link_bytes;           /* the links kept at the end (§10b), this process's */
    uint64_t linked_shots;         /* patch shots that took any receiver's light from kept links */
} animrad_experimental_stats;

/* Copies the last solve's experimental counters; as animrad_get_stats (struct_size checked, after a
 * solve that returned ANIMRAD_OK or ANIMRAD_ERROR_CANCELLED). */
ANIMRAD_API animrad_result animrad_get_experimental_stats(animrad_scene *scene, animrad_experimental_stats *out_stats);

#ifdef __cplusplus
}
#endif

#endif /* ANIMRAD_EXPERIMENTAL_H */
