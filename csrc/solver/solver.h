/*
 * The solver's state (docs/ALGORITHM.md §1), in the parts that live for different times:
 *   - topology: faces, receivers and the ray tracing scenes, fixed once built (topology.c,
 *     receivers.c);
 *   - patch_set: the shooting patches for one options.patch_faces (patches.c);
 *   - solve_state: radiosities and residuals of one solve (state.c, transfer.c);
 *   - components: the independent parts of the scene and their sums (components.c);
 *   - shot_buffers: what the passes of one shot write (shot.c and the passes);
 *   - work_share: what this process works on when several share the solve (share.c).
 * The passes take the parts they only read as const and the buffers they write, so what each may
 * change, and so what makes it deterministic (§13), shows in its signature. Included only by the
 * solver's files and by csrc/memory.c, which sizes its estimate from these structs.
 */
#ifndef ANIMRAD_SOLVER_H
#define ANIMRAD_SOLVER_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "constants.h"
#include "csr.h"
#include "internal.h"
#include "visibility.h"

#define ANIMRAD_NO_RECEIVER UINT32_MAX
#define ANIMRAD_NO_ROW UINT32_MAX

/* ---------------------------------------------------------------------------------------------
 * Topology (fixed after solver_build)
 * ------------------------------------------------------------------------------------------- */

typedef struct face_ref {
    uint32_t mesh, local;                /* mesh index and face index within it */
    uint32_t first_tri, tri_count;       /* into topology.face_tris (valid triangles only) */
    uint32_t first_corner, corner_count; /* into topology.face_corners */
} face_ref;

typedef struct receiver_ref {
    uint32_t mesh, vertex;
    uint32_t first_corner, corner_count; /* into topology.receiver_corners (mesh-local corners) */
    bool separated; /* its vertex's corners were split by a surface through it (§3) */
} receiver_ref;

typedef struct mesh_solver {
    uint32_t first_face, first_receiver;
    uint32_t geo_frames;       /* 1 for positions given once, else frame_count */
    uint32_t *corner_receiver; /* global receiver of each corner, or ANIMRAD_NO_RECEIVER */
    uint32_t *corner_face;     /* face of each corner, or UINT32_MAX when no triangle uses it */
    double *corner_area;       /* a third of each using triangle's area; per geo frame */
    double *face_area;         /* per face and geo frame */
} mesh_solver;

typedef struct topology {
    /* The scene's meshes (frozen while the solver lives), then the split meshes (§9b): mesh_list,
     * whose copies of the scene's share their arrays and whose split meshes own theirs. */
    const mesh *scene_meshes;
    mesh *mesh_list;
    uint32_t frames, mesh_count;
    uint32_t user_mesh_count; /* the scene's; from here on, split meshes */
    bool whole_faces;         /* built without splitting faces */
    uint64_t *split_faces;    /* the faces the split meshes replace (animrad_face_id) */
    uint32_t split_face_count;
    mesh_solver *meshes;
    uint32_t face_count, receiver_count;
    face_ref *faces;
    double *face_rho_max; /* per face: its largest reflectance over channels and frames */
    /* Per face, the share of its area that nothing rests on or encloses (§9a): face_open, or where it
     * may change between frames (face_open_row not ANIMRAD_NO_ROW) that row of face_open_frames. */
    double *face_open;
    uint32_t *face_open_row;
    double *face_open_frames; /* rows * frames */
    uint32_t *face_tris, *face_corners;
    receiver_ref *receivers;
    uint32_t *receiver_corners;
    /* Receiver geometry, per geo frame: slot r * geo_frames(mesh) + frame, via receiver_slot(). */
    size_t *receiver_slot_first;
    double *receiver_point, *receiver_normal, *receiver_offset;
    bool *receiver_static;
    visibility *vis;
    double scene_diagonal; /* bounding box diagonal */
    double sun_distance;   /* sun rays end this far back towards the sun: outside the scene */
} topology;

/* ---------------------------------------------------------------------------------------------
 * Shooting patches (rebuilt when options.patch_faces changes)
 * ------------------------------------------------------------------------------------------- */

/* A node of a patch's face tree (§4a): faces first .. first + count of the patch (positions in its
 * face list); children at left and left + 1 (left 0: a leaf, one face). */
typedef struct patch_node {
    uint32_t first, count;
    uint32_t parent, left; /* node indices within the patch; the root is its own parent */
} patch_node;

/* Adjacent faces of one mesh with one material (§4): coplanar, or a curved cluster. */
typedef struct patch_ref {
    uint32_t mesh;
    bool curved;                                   /* not coplanar: no boundary, its triangles' form factors */
    uint32_t first_face, face_count;               /* into patch_set.faces (global faces), in tree order */
    uint32_t first_node, node_count;               /* into patch_set.nodes: 2 * face_count - 1 */
    uint32_t first_tri, tri_count;                 /* into patch_set.tris (mesh-local) */
    uint32_t first_loop, loop_count;               /* into patch_set.loop_sizes: boundary loops */
    uint32_t first_loop_vertex, loop_vertex_count; /* into patch_set.loop_vertices (mesh-local) */
} patch_ref;

typedef struct patch_set {
    uint32_t limit; /* the patch_faces they were built for (0: none yet) */
    bool flat;      /* built without curved clusters */
    uint32_t count;
    patch_ref *patches;
    uint32_t *faces, *tris, *face_patch;
    patch_node *nodes;
    uint32_t max_faces;  /* the most faces in one patch (its tree has 2 * max_faces - 1 nodes) */
    uint32_t *loop_sizes, *loop_vertices;
    uint32_t max_loop_vertices, max_loop_size;
    size_t *area_first; /* patch -> first of its per-geo-frame areas in area */
    double *area;
    /* The residual reduction's chunks: consecutive patches of one mesh each (§10). */
    uint32_t chunk_count;
    uint32_t *chunk_first; /* chunk_count + 1: each chunk's first patch */
} patch_set;

/* ---------------------------------------------------------------------------------------------
 * One solve
 * ------------------------------------------------------------------------------------------- */

typedef struct sample_ref {
    uint32_t tri;      /* mesh-local triangle */
    double wa, wb, wc; /* barycentric weights, fixed for every frame */
} sample_ref;

typedef struct solve_state {
    uint32_t samples;
    sample_ref *face_samples;  /* face count * samples, in patch_set.faces order */
    double *gathered;          /* receiver rows * frames * 3 (§13a) */
    uint32_t *result_row;      /* after a shared solve, on process 0: each receiver's row in gathered */
    double *unshot;            /* face_count * frames * 3: each face's unshot radiance */
    double *patch_power;       /* patch count * frames: a patch's unshot power, summed over its faces */
    double *max_power;         /* patch count: largest unshot power over frames */
    uint64_t *patch_frames;    /* every patch * mask words: the frames it has shot into (§10b) */
    double *residual;          /* frames: unshot power */
    double *initial;           /* frames: unshot power after the lights */
    double *unshot_sum;        /* frames * 3: sum of unshot radiance * area (ambient) */
    double *area_total;        /* frames */
    double *rho_average;       /* frames * 3 */
    double *relative;          /* frames: the largest relative residual of any component or mesh */
    double *part_relative;     /* frames: the largest of any component alone */
    uint8_t *chunk_took;       /* chunk count: whether the shot reached any of its patches */
    double *partial;           /* chunk count * frames * PARTIAL_SUMS: residual reduction */
    bool ambient;              /* results include the ambient term */
} solve_state;

/* Stopping is relative per independent part of the scene (§11): meshes that exchanged light are
 * joined into one component (union-find), and a component's unshot power is compared with its own
 * power after the lights, per frame. */
typedef struct components {
    uint32_t *parent;       /* mesh_count: union-find parent */
    double *mesh_unshot;    /* mesh_count * frames * PARTIAL_SUMS: unshot power, unshot radiance * area */
    double *mesh_initial;   /* mesh_count * frames: unshot power after the lights */
    double *mesh_level;     /* mesh_count * frames: that and all the power shots have given it since */
    double *mesh_reference; /* mesh_count * frames: what its unshot power is measured against */
    double *mesh_area;      /* mesh_count * frames * 4: area, reflectance * area */
    double *mesh_ambient;   /* mesh_count * frames * 3: the ambient term of its component */
    double *scratch;        /* mesh_count * (COMPONENT_SUMS + 1): a frame's sums, peaks */
    double *weight;         /* mesh_count: shooter priority factor of the mesh's component */
} components;

/* A frame's sums per component (components.c): unshot power, power after the lights, unshot
 * radiance * area (3), area, reflectance * area (3). */
enum {
    SUM_RESIDUAL,
    SUM_INITIAL,
    SUM_UNSHOT,
    SUM_AREA = SUM_UNSHOT + 3,
    SUM_REFLECTED,
    SUM_LEVEL = SUM_REFLECTED + 3,
    COMPONENT_SUMS
};

/* Geometry of a shooter in one frame, prepared once per shot (shot.c). */
typedef struct shooter_frame {
    double *loop_points; /* loop_vertex_count * 3: the patch's boundary */
    double plane_normal[3], size; /* a curved cluster's: its area-weighted normal */
    uint32_t geo;                 /* the geo frame its positions were read from */
    bool curved;
    double center[3], radius; /* a disk around the boundary, in the plane (a curved cluster's: a
                               * sphere around its faces): for the near-field test */
    double *node_center;  /* patch nodes * 3: area-weighted centre of the node's faces */
    double *node_radius;  /* patch nodes: a sphere around the centre holding the node's faces */
    double *node_area;    /* patch nodes */
    double *node_normal;  /* patch nodes * 3: a curved cluster's nodes' area-weighted unit normals */
    double *points;  /* face_count * samples * 3: the patch's faces' sample positions */
    double *normals; /* the same: their triangle's unit normal */
    float *targets;  /* the same: ray targets, offset off the shooter */
    double area;
} shooter_frame;

typedef struct shot_buffers {
    double *unoccluded;      /* receiver_count * frames: unoccluded form factor */
    double *contrib;         /* receiver_count * frames * 3: radiance gathered from the shot */
    bool *receiver_uniform;  /* receiver_count: the same contribution in every active frame */
    double *face_energy;     /* face_count * frames * 3: power taken per active frame and channel */
    bool *face_uniform;      /* face_count: the same energy in every active frame (stored once) */
    uint32_t *active_frames; /* frames shot in this step */
    uint64_t *frame_mask;    /* the same as a mask */
    uint32_t *frame_slot;    /* frames: each frame's active slot in this step, or UINT32_MAX */
    uint32_t *link_frames;   /* frames a patch's static pairs are traced in (§10b) */
    uint64_t *link_mask;     /* the same as a mask */
    uint32_t *link_slot;     /* frames: each link frame's slot in link_frames, or UINT32_MAX */
    double *shot_radiance;   /* frames * 3: a light's intensity per active frame */
    double *node_radiance;   /* largest patch's nodes * frames * 3: each node's, per active frame */
    double *node_centroid;   /* largest patch's nodes * frames * 9: per channel, the centre of its power */
    double *shot_power;      /* frames * 3: sum over the shooter's faces of area * |radiance| */
    double *scale;           /* frames: energy bound per active frame */
    double *chunk_reflected; /* chunk count * frames * 3: the energy bound's sum per chunk */
    shooter_frame *shooter;  /* shooter_frames */
    uint32_t shooter_frames; /* frames when any mesh moves, else 1 */
} shot_buffers;

/* This process's share of a solve (§13a): the patches of consecutive reduction chunks, their faces,
 * the receivers their corners use. The per-frame arrays of faces and receivers hold rows for these
 * alone (receiver_row, face_row; the patch powers from patch_first on). One process alone owns
 * everything (the lists and row maps are NULL: rows are indices). */
typedef struct work_share {
    const animrad_distribution *distribution; /* NULL: alone (or a distribution of one process) */
    uint32_t rank, size;
    uint32_t *rank_chunk, *rank_patch; /* size + 1: process k owns chunks and patches from [k] to [k + 1] */
    uint32_t patch_first, patch_end;   /* this process's */
    uint32_t face_count, receiver_count;
    uint32_t *faces;         /* the owned patches' faces, in patch order */
    uint32_t *receivers;     /* the receivers traced here, ascending: the faces' corners' and the home ones */
    uint32_t *receiver_home; /* receiver_count of the scene: the process its gathered light is read from */
    uint32_t *receiver_row;  /* receiver_count of the scene: its row here, or ANIMRAD_NO_ROW */
    uint32_t *face_row;      /* face_count of the scene: the same for faces */
    uint32_t *rank_row;      /* size + 1: k, one row per process */
    size_t *scratch_first;   /* size + 1: the parts of an exchange, in doubles */
    double *scratch;         /* the exchanges per shot */
} work_share;

/* The counters summed over the processes at the end: rays, dynamic rays, form factors, filter calls. */
enum { COUNTERS = 4 };

static inline uint32_t share_receiver_count(const work_share *w, const topology *t)
{
    return w->receivers ? w->receiver_count : t->receiver_count;
}
static inline uint32_t share_receiver(const work_share *w, uint32_t i)
{
    return w->receivers ? w->receivers[i] : i;
}
static inline uint32_t share_face_count(const work_share *w, const topology *t)
{
    return w->faces ? w->face_count : t->face_count;
}
static inline uint32_t share_face(const work_share *w, uint32_t i)
{
    return w->faces ? w->faces[i] : i;
}
static inline size_t receiver_row(const work_share *w, uint32_t r)
{
    return w->receiver_row ? w->receiver_row[r] : r;
}
static inline size_t face_row(const work_share *w, uint32_t face)
{
    return w->face_row ? w->face_row[face] : face;
}
static inline size_t patch_row(const work_share *w, uint32_t patch)
{
    return patch - w->patch_first;
}

/* Links (links.c, §10b): what a receiver takes from a patch, kept from the patch's first shot. A
 * record is one receiver's cut of one patch, for every frame (a static pair, frame
 * LINK_ALL_FRAMES) or one frame; its entries are the cut's nodes with their visible form factor,
 * one value for all frames or (node | LINK_PER_FRAME) a run of per-frame values in the pool.
 *
 * A run is 32-bit words: the node's unoccluded form factor F (a float), then a 2-bit code per
 * frame, 16 a word (LINK_CODE_*), then the values coded LINK_CODE_OWN in frame order. A node is
 * wholly seen or wholly hidden in most frames, and a moving object crosses it in a few, so most
 * frames take no word of their own. */
#define LINK_ALL_FRAMES UINT32_MAX
#define LINK_PER_FRAME 0x80000000u

typedef struct link_record {
    uint32_t receiver, frame;
    uint32_t first, count; /* its entries */
} link_record;

typedef struct link_entry {
    uint32_t node; /* in the patch's tree, | LINK_PER_FRAME when its value differs between frames */
    union {
        float seen;    /* its form factor times the visible fraction of its rays */
        uint32_t pool; /* LINK_PER_FRAME: the first word of its run in the pool */
    } value;
} link_entry;

enum { LINK_CODE_HIDDEN = 0, LINK_CODE_SEEN = 1, LINK_CODE_OWN = 2 };

static inline uint32_t link_code_words(uint32_t frames)
{
    return (frames + 15) / 16;
}

/* The frames coded LINK_CODE_OWN in a word of codes. */
static inline uint32_t link_own_count(uint32_t codes)
{
    return (uint32_t)__builtin_popcount((codes >> 1) & ~codes & 0x55555555u);
}

/* Reads a run's values; frames read in rising order cost a step each. */
typedef struct link_run_reader {
    const uint32_t *run;
    uint32_t code_words;
    uint32_t word;       /* code words before it are counted in own_before */
    uint32_t own_before; /* values of their own in those words */
} link_run_reader;

static inline link_run_reader link_run_reader_init(const uint32_t *run, uint32_t frames)
{
    return (link_run_reader){.run = run, .code_words = link_code_words(frames)};
}

/* The place among the run's own values of a frame coded LINK_CODE_OWN. */
static inline uint32_t link_run_own_index(link_run_reader *r, uint32_t frame)
{
    const uint32_t *codes = r->run + 1;
    uint32_t word = frame >> 4;
    if (word < r->word)
        r->word = r->own_before = 0;
    for (; r->word < word; r->word++)
        r->own_before += link_own_count(codes[r->word]);
    return r->own_before + link_own_count(codes[word] & ((1u << 2 * (frame & 15)) - 1));
}

/* The run's value in a frame: 0, F, or the frame's own. */
static inline float link_run_value(link_run_reader *r, uint32_t frame)
{
    const uint32_t *codes = r->run + 1;
    uint32_t code = codes[frame >> 4] >> 2 * (frame & 15) & 3;
    float value = 0.0f;
    if (code == LINK_CODE_SEEN)
        memcpy(&value, r->run, sizeof value);
    else if (code == LINK_CODE_OWN)
        memcpy(&value, codes + r->code_words + link_run_own_index(r, frame), sizeof value);
    return value;
}

/* Records, entries and per-frame values, growing. */
typedef struct link_list {
    link_record *records;
    link_entry *entries;
    uint32_t *pool; /* the entries' runs */
    size_t record_count, entry_count, pool_count;
    size_t record_capacity, entry_capacity, pool_capacity;
    bool failed; /* an append ran out of memory: the list is incomplete */
} link_list;

typedef struct patch_links {
    link_list static_list;   /* the static receivers' records, of every frame */
    uint64_t *static_frames; /* mask words: the frames they were traced in, or NULL: none kept */
    link_list frame_list;    /* the records of one frame each */
    uint64_t *frames_built;  /* mask words: frames whose records of one frame all exist */
} patch_links;

typedef struct link_store {
    patch_links *patches; /* patch_set.count, or NULL: nothing is kept (per-frame mode, a budget of none) */
    uint32_t patch_count, mask_words;
    size_t bytes, budget;
    uint64_t linked_shots; /* shots that took light from kept links */
    bool full; /* the budget was reached: no more patches are kept */
} link_store;

struct solver {
    topology topology;
    patch_set patches;
    work_share share;
    solve_state state;
    components components;
    shot_buffers shot;
    link_store links;
};

/* What is being shot: a patch, or a light, into the frames active_frames[0 .. active_count). */
typedef struct shot {
    uint32_t patch; /* UINT32_MAX for a light */
    const light *light;
    bool shooter_static; /* same geometry in every frame: one form factor per static receiver */
    bool unshadowed;     /* nothing blocks the shooter's light: a light's casts_no_shadows, a mesh's shoots_unshadowed */
    uint32_t active_count;
    const uint32_t *active_frames;
    const uint64_t *frames; /* the active frames as a mask */
    const uint32_t *frame_slot; /* each frame's active slot, or UINT32_MAX */
    /* The frames a patch's static pairs are traced in: where its mesh is present when links are
     * kept (so one record serves every later shot), the active frames otherwise. */
    const uint32_t *link_frames;
    const uint64_t *link_mask;
    const uint32_t *link_slot; /* each link frame's slot in link_frames */
    uint32_t link_frame_count;
    const double *radiance; /* a light's: active_count * 3, its intensity per active frame */
    const double *node_radiance; /* a patch's: node_count * active_count * 3, the nodes' radiance */
    const double *node_centroid; /* node_count * active_count * 9: per channel, their power's centre */
    double opening;         /* a node is one source where its radius < opening * distance (§10a) */
    const work_share *share; /* the receivers and faces this process works on */
} shot;

/* Per worker thread: scratch of the passes, sized for the solve. */
typedef struct thread_state {
    visibility_query query;
    uint64_t *single_frame;  /* mask_words */
    double *visible;         /* largest patch's nodes * frames: weight of the rays that got through */
    double *weights;         /* largest patch's nodes * samples: one receiver's rays */
    uint32_t *ray_sample;    /* the same: the sample each ray goes to */
    float *targets;          /* 3: a light's ray target */
    double *polygon_scratch; /* 9 * largest boundary loop */
    uint32_t *cut;           /* largest patch's nodes: the nodes a receiver takes the shot from */
    double *cut_factor;      /* the same: each one's unoccluded form factor */
    double *cut_weight;      /* the same: the sum of its rays' weights */
    link_entry *cut_entries; /* the same: the cut as a link's entries */
    uint32_t *cut_pool;      /* largest patch's nodes * link_run_capacity(frames): their runs */
    float *cut_values;       /* frames: one node's values per frame slot, as its run is written */
    double *split_seen;      /* frames: a node's visible weight per frame slot, as its children replace it */
    uint64_t *split_frames;  /* mask_words: the frames its children trace */
    link_list pending;       /* the records traced in this shot, to be kept */
    uint64_t form_factors;
} thread_state;

/* What a solve was asked for, with the defaults applied (solve.c). */
typedef struct solve_settings {
    animrad_mode mode;
    uint64_t max_shots;
    double tolerance;
    uint32_t samples, threads, seed, patch_faces;
    double opening; /* §10a: where a patch's node is one source */
    uint64_t link_budget; /* §10b: bytes the links may take (0: none kept) */
    bool ambient, overshoot;
    bool whole_faces; /* §9b: no face split */
    bool flat_patches; /* §4: no curved clusters */
    const uint64_t *sequence; /* replay: shoot exactly these faces' patches in order */
    uint64_t sequence_length;
    animrad_progress_fn progress;
    void *progress_user_data;
    const animrad_distribution *distribution;
} solve_settings;

/* One call of animrad_solve: the solver, its settings, the worker threads and the counters. */
typedef struct solve_run {
    animrad_scene *scene; /* its lights, statistics and shot history */
    struct solver *s;
    thread_state *threads;
    uint32_t thread_count;
    solve_settings settings;
    double start;
} solve_run;

/* ---------------------------------------------------------------------------------------------
 * Inline accessors
 * ------------------------------------------------------------------------------------------- */

static inline size_t receiver_slot(const topology *t, uint32_t r, uint32_t frame)
{
    return t->receiver_slot_first[r] +
           (t->receiver_static[r] || t->meshes[t->receivers[r].mesh].geo_frames == 1 ? 0 : frame);
}

static inline double face_area(const topology *t, uint32_t face, uint32_t frame)
{
    const face_ref *fr = &t->faces[face];
    const mesh_solver *ms = &t->meshes[fr->mesh];
    return ms->face_area[(size_t)(ms->geo_frames > 1 ? frame : 0) * t->scene_meshes[fr->mesh].desc.face_count + fr->local];
}

/* The share of a face's area that light reaches and leaves in a frame (§9a). */
static inline double face_open_share(const topology *t, uint32_t face, uint32_t frame)
{
    uint32_t row = t->face_open_row[face];
    return row == ANIMRAD_NO_ROW ? t->face_open[face] : t->face_open_frames[(size_t)row * t->frames + frame];
}

/* The area a face takes and sends light through: what rests on it or encloses it covers the rest. */
static inline double face_open_area(const topology *t, uint32_t face, uint32_t frame)
{
    return face_area(t, face, frame) * face_open_share(t, face, frame);
}

static inline double patch_area(const topology *t, const patch_set *ps, uint32_t patch, uint32_t frame)
{
    return ps->area[ps->area_first[patch] + (t->meshes[ps->patches[patch].mesh].geo_frames > 1 ? frame : 0)];
}

/* A patch's reflectance in a frame (the material of its faces). */
static inline const float *patch_reflectance(const topology *t, const patch_set *ps, uint32_t patch, uint32_t frame)
{
    const patch_ref *pr = &ps->patches[patch];
    return mesh_reflectance(&t->scene_meshes[pr->mesh], frame) + 3 * (size_t)t->faces[ps->faces[pr->first_face]].local;
}

/* Frame masks: one bit a frame, 64 frames a word. */
static inline size_t frame_mask_words(size_t frames)
{
    return (frames + 63) / 64;
}

static inline bool frame_in_mask(const uint64_t *mask, uint32_t frame)
{
    return mask[frame >> 6] >> (frame & 63) & 1;
}

static inline void frame_mask_add(uint64_t *mask, uint32_t frame)
{
    mask[frame >> 6] |= (uint64_t)1 << (frame & 63);
}

/* Adds the n frames of frame_list to mask. */
static inline void frame_mask_add_list(uint64_t *mask, const uint32_t *frame_list, uint32_t n)
{
    for (uint32_t j = 0; j < n; j++)
        frame_mask_add(mask, frame_list[j]);
}

/* Sets own->single_frame to the mask of one frame. */
static inline void set_single_frame(thread_state *own, uint32_t frame)
{
    memset(own->single_frame, 0, own->query.mask_words * sizeof *own->single_frame);
    frame_mask_add(own->single_frame, frame);
}

static inline double unshot_power(const double *dl, double area)
{
    return (fabs(dl[0]) + fabs(dl[1]) + fabs(dl[2])) * area;
}

/* ---------------------------------------------------------------------------------------------
 * Building (topology.c, receivers.c, patches.c)
 * ------------------------------------------------------------------------------------------- */

/* Builds the topology of the scene's meshes (frozen from now on): the ray tracing scenes first,
 * then faces, receivers and their geometry. On failure writes error and returns a code. */
animrad_result topology_build(topology *t, const animrad_scene *scene, uint32_t threads, bool whole_faces,
                              double *seconds_bvh, char *error, size_t error_size);
void topology_free(topology *t);

/* The split meshes (§9b): the sub-faces of every face that a surface hangs just off, in meshes
 * after the scene's (t->scene_meshes becomes t->mesh_list). Runs after the ray tracing scenes are
 * built and before the faces. False when out of memory. */
bool gap_split_build(topology *t, const mesh *meshes, uint32_t mesh_count, uint32_t threads, bool whole_faces);
/* After contact_build: the faces the split meshes replace take and send nothing (open share 0). */
void gap_split_retire(topology *t);
void gap_split_free(topology *t);

/* The valid triangles of mesh m by face, in triangle order. False (nothing held) when out of memory. */
bool mesh_face_triangles(const mesh *m, csr *out);

/* Groups corners into receivers (§2, §3) and computes their geometry per geo frame. */
bool receivers_build(topology *t);
/* Each face's open share (§9a), per frame where its mesh moves or moving meshes come near it.
 * False when out of memory. */
bool contact_build(topology *t, uint32_t threads);

/* Each vertex's first vertex at bitwise the same position (NULL when out of memory): meshes split
 * at hard edges or seams (one vertex per normal or UV) close by their positions, not their
 * indices. */
uint32_t *welded_vertices(const mesh *m);
/* The starts of the CONTACT_SPLIT^2 probes of a triangle of a face of face_area along its normal
 * (§9a): its midpoint points lifted off it by the ray offset, in the ray tracer's coordinates. */
void probe_origins(const topology *t, double (*points)[3], const double normal[3], double face_area,
                   float (*origins)[3]);

/* Groups the faces into patches of at most limit faces (§4). False when out of memory (the set is
 * then freed). */
bool patches_build(patch_set *ps, const topology *t, uint32_t limit, bool flat);
void patches_free(patch_set *ps);
/* The passes' work a patch's faces bring: their corners, times the frames where the mesh moves (its
 * receivers are traced in every frame). */
uint64_t patch_work(const topology *t, const patch_set *ps, uint32_t patch);
/* Reorders patch p's faces into tree order and writes its nodes from *next_node on (§4a). False
 * when out of memory. */
bool patch_tree_build(patch_set *ps, const topology *t, patch_ref *p, uint32_t *next_node);

/* ---------------------------------------------------------------------------------------------
 * One solve (state.c, samples.c, shot.c, the passes, transfer.c, components.c)
 * ------------------------------------------------------------------------------------------- */

/* Allocates the state, components and shot buffers of a solve, with rows for s->share's faces and
 * receivers, and sets them to the scene's emission (§5). False when out of memory (what was
 * allocated is freed by solve_state_free). */
bool solve_state_init(struct solver *s, uint32_t samples, uint32_t seed, bool ambient);
void solve_state_free(struct solver *s);
/* The shooter frames a solve prepares: every frame when a mesh moves, else one. */
uint32_t shooter_frames(const topology *t);

/* The stratified samples of every face (§6), in patch_set.faces order. */
void samples_build(const topology *t, const patch_set *ps, uint32_t samples, uint32_t seed, sample_ref *out);
/* The points of the midpoint rule on split^2 sub-triangles of triangle v: their centroids. */
void midpoint_points(const double v[9], int split, double (*points)[3]);

/* The form factor from a receiver at p (normal n) to a light in a frame, and the ray target (§7);
 * for a distant set the sum of its directions' (its gather traces them one by one). */
double light_factor(const light *l, uint32_t frame, const double p[3], const double n[3], double sun_distance,
                    double target[3]);

/* The exact unoccluded form factor from a point p (normal n) to a patch prepared in sf: of its
 * outline (§6), or for a curved cluster the sum of its triangles'. scratch holds the outline's
 * clipping (thread_state.polygon_scratch). */
double patch_factor(const topology *t, const patch_set *ps, const patch_ref *pr, const shooter_frame *sf,
                    const double p[3], const double n[3], double *scratch);
/* A face's exact unoccluded form factor: its triangles' together, in geo frame geo. */
double face_factor(const topology *t, uint32_t face, uint32_t geo, const double p[3], const double n[3]);

/* Pass 1: the unoccluded form factor of every receiver in every active frame (§6). */
void form_factor_pass(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, thread_state *ts,
                      uint32_t threads);
/* Pass 2: the radiance each receiver gathers, its form factor times the visible fraction of its
 * rays in its frame times the shot's radiance, face by face near a patch (§8, §10a). */
void visibility_pass(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh, shot_buffers *b,
                     thread_state *ts, uint32_t threads, link_store *links);

/* One receiver's rays in a shot: from origin, in the frames set in `frames` (frame_count slots,
 * frame_numbers their frames, frame_slot each of those frames' slot, first the first slot's active
 * frame). */
typedef struct receiver_rays {
    const double *point, *normal;
    double factor; /* its unoccluded form factor to the shooter */
    float origin[3];
    const uint64_t *frames;
    const uint32_t *frame_numbers;
    const uint32_t *frame_slot; /* frame -> slot, for the frames of frame_numbers (unused with one slot) */
    uint32_t frame_count, first;
    bool unshadowed; /* nothing blocks the shooter's light (it casts no shadows): no ray is traced */
} receiver_rays;

/* Traces rays first_ray .. first_ray + ray_count of a receiver (ray i to targets[ray_target[i]],
 * or to targets[i] when ray_target is NULL, weighted by own->weights[i]); sets, for each group g
 * of group_size rays they cover, own->visible[g * frame_count + slot] to the weight of its rays
 * that get through in that slot's frame (every ray in every slot when rr->unshadowed)
 * (visibility_pass.c). */
void trace_rays(const topology *t, thread_state *own, const receiver_rays *rr, const float *targets,
                const uint32_t *ray_target, uint32_t first_ray, uint32_t ray_count, uint32_t group_size);
/* A receiver's link to the patch being shot (hierarchy.c, §10a): its cut, traced in its frame
 * slots, as entries in own->cut_entries and own->cut_pool (per-frame values by frame number);
 * returns their count. */
uint32_t hierarchy_link(const topology *t, const patch_set *ps, const solve_state *st, const shot *sh,
                        const shooter_frame *sf, uint32_t geo, const receiver_rays *rr, thread_state *own);
/* The radiance a record's receiver gathers from the patch being shot, in each active frame the
 * record holds: written to its slots of b->contrib. */
void hierarchy_apply(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, const link_record *rec,
                     const link_entry *entries, const uint32_t *pool);

/* The link store (links.c, §10b). Init keeps nothing when budget is 0 (false when out of memory). */
bool links_init(link_store *store, uint32_t patch_count, uint32_t frames, uint64_t budget);
void links_free(link_store *store);
/* The store's links of a patch, or NULL when they are not kept and will not be. */
patch_links *links_of(link_store *store, uint32_t patch);
/* Whether the records of the patch's static pairs traced in the shot's link frames are kept. */
bool links_static_kept(const link_store *store, const patch_links *pl, const shot *sh);
/* Whether the records of the patch's pairs in one frame are kept. */
bool links_frame_kept(const patch_links *pl, uint32_t frame);
/* Appends a record and its entries to a list (nothing for a record of no node); sets list->failed
 * when out of memory. */
void link_list_append(link_list *list, const link_record *rec, const link_entry *entries, const uint32_t *pool,
                      uint32_t frames);
/* The most words a run of `frames` frames takes. */
size_t link_run_capacity(uint32_t frames);
/* Writes the run of a node with unoccluded form factor `full` and value values[j] in frame
 * frame_numbers[j] (0 in every other frame) at run. */
void link_run_encode(float full, const float *values, const uint32_t *frame_numbers, uint32_t count,
                     uint32_t frames, uint32_t *run);
/* Moves the threads' pending records into the patch's links (its static ones replacing those of
 * other link frames), within the budget (else drops them and keeps no more patches), and marks
 * what the shot traced as kept. */
void links_keep(link_store *store, patch_links *pl, thread_state *ts, uint32_t threads, const shot *sh,
                uint32_t frames);
void link_list_free(link_list *list);

/* Pass 3: the power each face takes from the shot, per active frame (§9). */
void face_energy_pass(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, thread_state *ts,
                      uint32_t threads);
/* The energy bound: scale[j] <= 1 so no frame's transfer reflects more than the shooter sent (§9);
 * summed per chunk (the owned ones here), the chunks exchanged, then in chunk order. */
void bound_energy(const topology *t, const patch_set *ps, const shot *sh, shot_buffers *b, work_share *w,
                  double *scale);

/* Transfers the shot into this process's receivers and chunks, exchanges the chunks' sums and
 * refreshes the residual reduction (§10). */
void transfer(const topology *t, const patch_set *ps, const shot *sh, const shot_buffers *b, solve_state *st,
              components *c, work_share *w, uint32_t threads, bool update_max_power, bool monotone);

/* Components (§11, §12). */
void components_reset(components *c, uint32_t mesh_count);
void components_join(components *c, const patch_set *ps, const solve_state *st, const shot *sh);
void components_update(components *c, const topology *t, solve_state *st);
void components_frame_weights(components *c, const topology *t, uint32_t frame);
static inline double ambient_term(const components *c, uint32_t frames, uint32_t mesh_index, uint32_t frame,
                                  int channel)
{
    return c->mesh_ambient[((size_t)mesh_index * frames + frame) * 3 + channel];
}

/* Shots (shot.c): a patch into those of the given frames where it has unshot radiance, a light
 * into every frame where it shines, and nothing into every frame (refreshing every residual). */
void shoot_patch(solve_run *run, uint32_t patch, const uint32_t *frames, uint32_t frame_count);
void shoot_light(solve_run *run, const light *l);
void refresh_residuals(solve_run *run);

/* Several processes (share.c, §13a). Build and free this process's share; then, called on every
 * process in the same order: the best shooter of all from each one's (*best, *best_power); a
 * broadcast from root; each chunk's terms (rows of width doubles, the owners' filled in) to all;
 * the chunks' partial sums and took-light flags to all; whether a flag (a cancel, an allocation
 * that failed) is set on any process; at the end
 * every receiver's gathered light from its home, and the counters summed. Each does nothing for
 * one process alone. */
bool work_share_build(work_share *w, const topology *t, const patch_set *ps, const animrad_distribution *d);
void work_share_free(work_share *w);
uint32_t work_share_patch_owner(const work_share *w, uint32_t patch);
void work_share_best_shooter(work_share *w, uint32_t *best, double *best_power);
void work_share_broadcast(work_share *w, void *data, size_t bytes, uint32_t root);
void work_share_chunk_terms(work_share *w, double *terms, size_t width);
void work_share_chunk_sums(work_share *w, const topology *t, const patch_set *ps, solve_state *st);
bool work_share_any(work_share *w, bool flag);
/* Process 0's gathered light becomes every receiver's (in the order it arrives, result_row saying
 * where each is); the others' is freed. False when out of memory on process 0. */
bool work_share_gathered(work_share *w, const topology *t, solve_state *st);
/* Sums the counters over the processes; returns the largest first counter (rays) of one process. */
uint64_t work_share_counters(work_share *w, uint64_t counters[COUNTERS]);

/* The solve loops (solve_loops.c, §5) and the largest over frames of the relative residual. */
animrad_result solve_simultaneous(solve_run *run);
animrad_result solve_per_frame(solve_run *run);
double largest_relative_residual(const struct solver *s);


#endif
