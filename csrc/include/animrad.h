/*
 * animrad.h — the public API of libanimrad, a diffuse radiosity solver for every frame of an
 * animation at once.
 *
 * Method: simultaneous progressive refinement (Müller, Stamminger & Purgathofer): Wallace-style
 * ray-traced progressive refinement run for all frames with one shooter order. docs/ALGORITHM.md
 * in the repository states the method as built, section by section. Rays are traced with Embree 3
 * or 4.
 *
 * Conventions used by every function below:
 *   - Every fallible function returns an animrad_result. On failure the scene (when there is one)
 *     keeps a readable message: animrad_scene_last_error(). The library never aborts, exits or
 *     prints.
 *   - Input arrays are copied; the caller may free them as soon as the call returns.
 *   - Radiance is linear RGB in the caller's units: an emitting face of radiance E reads E, and a
 *     diffuse face of reflectance rho under irradiance Irr reads rho * Irr / pi.
 *   - Frames are numbered 0 .. frame_count-1. "Per frame" arrays are frame-major: all of frame 0,
 *     then all of frame 1, and so on.
 *   - Surfaces receive and emit on the side their geometric normal points to (counter-clockwise
 *     winding of triangle_vertices); both sides block light.
 *   - A scene handle may be used by one thread at a time. Distinct scenes are independent: the
 *     library holds no global mutable state.
 */
#ifndef ANIMRAD_H
#define ANIMRAD_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Defined here unless the includer defines it first (e.g. as dllimport, or empty for a static
 * build). */
#ifndef ANIMRAD_API
#if defined(_WIN32)
#define ANIMRAD_API __declspec(dllexport)
#else
#define ANIMRAD_API __attribute__((visibility("default")))
#endif
#endif

/* Before 1.0 every minor version may change the ABI: the shared library's SONAME is
 * libanimrad.so.MAJOR.MINOR, and a binding checks animrad_version() against the version it mirrors. */
#define ANIMRAD_VERSION_MAJOR 0
#define ANIMRAD_VERSION_MINOR 5
#define ANIMRAD_VERSION_PATCH 0
#define ANIMRAD_VERSION (ANIMRAD_VERSION_MAJOR * 10000 + ANIMRAD_VERSION_MINOR * 100 + ANIMRAD_VERSION_PATCH)

/* Reflectance values at or above this are clamped to it (and counted as a warning): the solver's
 * convergence needs rho < 1. */
#define ANIMRAD_MAX_REFLECTANCE 0.999f

/* Largest magnitude of a coordinate (vertex or light position): rays between such points stay
 * within the range Embree can trace. Larger values are refused. */
#define ANIMRAD_MAX_COORDINATE 1e15f

/* Largest emitted radiance or light intensity accepted (so no sum of them overflows a float). */
#define ANIMRAD_MAX_RADIANCE 1e30f

/* Largest number of worker threads accepted in animrad_options. */
#define ANIMRAD_MAX_THREADS 1024u

/* Largest options.patch_faces accepted, and the default: up to 64 coplanar faces shoot together,
 * each with its own radiance (docs/ALGORITHM.md §10a), so the shots are fewer and the answer is
 * still each face's. */
#define ANIMRAD_MAX_PATCH_FACES 256u
#define ANIMRAD_DEFAULT_PATCH_FACES 64u

/* Largest options.samples accepted, and the default. */
#define ANIMRAD_MAX_SAMPLES 1024u
#define ANIMRAD_DEFAULT_SAMPLES 16u

/* options.tolerance when it and max_shots are 0. */
#define ANIMRAD_DEFAULT_TOLERANCE 1e-3

/* Largest frame count a scene accepts. */
#define ANIMRAD_MAX_FRAMES 100000u

/* Largest direction_count of a distant light set. */
#define ANIMRAD_MAX_DIRECTIONS 65536u

typedef enum animrad_result {
    ANIMRAD_OK = 0,
    ANIMRAD_ERROR_INVALID_ARGUMENT = 1, /* a NULL pointer, a count or index out of range, NaN/Inf */
    ANIMRAD_ERROR_OUT_OF_MEMORY = 2,    /* an allocation failed; the scene is unchanged */
    ANIMRAD_ERROR_LIMIT = 3,            /* a size the library cannot represent (overflow) */
    ANIMRAD_ERROR_STATE = 4,            /* a call in the wrong order (e.g. results before solve) */
    ANIMRAD_ERROR_EMBREE = 5,           /* Embree reported an error; the message has its text */
    ANIMRAD_ERROR_CANCELLED = 6,        /* the progress callback asked to stop */
    ANIMRAD_ERROR_IO = 7,               /* a file could not be opened, read or written */
    ANIMRAD_ERROR_FORMAT = 8            /* a scene file is malformed, truncated or of another version */
} animrad_result;

/* A static English name for a result code ("ok", "invalid argument", ...). Never NULL. */
ANIMRAD_API const char *animrad_result_string(animrad_result result);

/* The library version as MAJOR * 10000 + MINOR * 100 + PATCH (ANIMRAD_VERSION of its build). */
ANIMRAD_API uint32_t animrad_version(void);

/* The limits and defaults above, for bindings that cannot read this header. */
typedef struct animrad_limits {
    uint32_t struct_size; /* sizeof(animrad_limits): set by the caller */
    uint32_t max_frames, max_threads, max_patch_faces, max_samples, default_samples, default_patch_faces;
    double default_tolerance;
    float max_reflectance, max_coordinate, max_radiance;
} animrad_limits;

/* Fills *out with the ANIMRAD_MAX_* and ANIMRAD_DEFAULT_* values of the library. Returns
 * ANIMRAD_ERROR_INVALID_ARGUMENT for a NULL out or an out->struct_size other than
 * sizeof(animrad_limits) (then nothing is written). */
ANIMRAD_API animrad_result animrad_get_limits(animrad_limits *out);

/* The public structs, for animrad_struct_size. */
typedef enum animrad_struct {
    ANIMRAD_STRUCT_MESH_DESC = 0,
    ANIMRAD_STRUCT_MESH_INFO = 1,
    ANIMRAD_STRUCT_LIGHT_DESC = 2,
    ANIMRAD_STRUCT_MESH_COUNTS = 3,
    ANIMRAD_STRUCT_OPTIONS = 4,
    ANIMRAD_STRUCT_STATS = 5,
    ANIMRAD_STRUCT_SHOT_RECORD = 6,
    ANIMRAD_STRUCT_LIMITS = 7
} animrad_struct;

/* sizeof the struct as the library was built, or 0 for an unknown value: a binding that mirrors
 * the structs (e.g. with ctypes) compares its sizes with these before any other call. */
ANIMRAD_API size_t animrad_struct_size(animrad_struct which);

typedef struct animrad_scene animrad_scene;

/* ---------------------------------------------------------------------------------------------
 * Scene
 * ------------------------------------------------------------------------------------------- */

/* Creates an empty scene of frame_count frames (1 .. ANIMRAD_MAX_FRAMES).
 * On success *out_scene owns a new scene that the caller destroys with animrad_scene_destroy().
 * On failure *out_scene is NULL. */
ANIMRAD_API animrad_result animrad_scene_create(uint32_t frame_count, animrad_scene **out_scene);

/* Releases the scene and everything it owns. NULL is allowed and does nothing. */
ANIMRAD_API void animrad_scene_destroy(animrad_scene *scene);

/* The number of frames given at creation (0 for NULL). */
ANIMRAD_API uint32_t animrad_scene_frame_count(const animrad_scene *scene);

/* The message of the last failed call on this scene, or "" when the last call succeeded.
 * The string lives until the next call on the scene. Never NULL (NULL scene: a static message). */
ANIMRAD_API const char *animrad_scene_last_error(const animrad_scene *scene);

/* Warnings collected while adding meshes (clamped reflectance, degenerate triangles, ...): one
 * message per kind and mesh, naming the mesh and the first offending element. */
ANIMRAD_API uint32_t animrad_scene_warning_count(const animrad_scene *scene);
/* Warning i (0-based), or NULL when i is out of range. Lives as long as the scene. */
ANIMRAD_API const char *animrad_scene_warning(const animrad_scene *scene, uint32_t index);

/* ---------------------------------------------------------------------------------------------
 * Meshes
 *
 * A mesh has fixed topology. Triangles index vertices (positions) and, per triangle corner, an
 * output corner (results are reported per output corner, e.g. Blender's face corners/loops).
 * Each triangle belongs to one output face (e.g. a Blender polygon); reflectance and emission are
 * given per output face, and output faces are the shooting patches of progressive refinement.
 *
 * Receivers are the points where radiance is computed: corners that share a vertex and a normal
 * (the normals of the first frame equal within 1e-5 after normalisation) share one receiver, so
 * smooth surfaces stay smooth and hard edges stay hard.
 *
 * A mesh is static when its positions are given once and it is present in every frame; static
 * meshes are traced and their form factors computed once for all frames.
 * ------------------------------------------------------------------------------------------- */
typedef struct animrad_mesh_desc {
    const char *name; /* shown in messages; copied; NULL means "mesh N" */

    uint32_t vertex_count;   /* >= 1 */
    uint32_t triangle_count; /* >= 1 */
    uint32_t corner_count;   /* output corners, >= 1 */
    uint32_t face_count;     /* output faces, >= 1 */

    const uint32_t *triangle_vertices; /* 3 per triangle, each < vertex_count */
    const uint32_t *triangle_corners;  /* 3 per triangle, each < corner_count; a corner is used
                                          with one vertex and one face only */
    const uint32_t *triangle_faces;    /* 1 per triangle, each < face_count */

    /* 3 floats per vertex; vertex_count * 3 floats, or frame_count times that when
     * positions_per_frame is nonzero. Finite, |x| <= ANIMRAD_MAX_COORDINATE. */
    const float *positions;
    /* 3 floats per output corner, given as often as positions. Finite; a zero normal is replaced
     * by its triangle's geometric normal (warning). */
    const float *corner_normals;
    uint8_t positions_per_frame;

    /* 3 floats (RGB) per face in [0, 1); values >= ANIMRAD_MAX_REFLECTANCE are clamped to it
     * (warning). face_count * 3 floats, or frame_count times that when reflectance_per_frame. */
    const float *reflectance;
    uint8_t reflectance_per_frame;

    /* Emitted radiance, 3 floats (RGB, 0 .. ANIMRAD_MAX_RADIANCE) per face, or NULL for none. face_count * 3
     * floats, or frame_count times that when emission_per_frame. */
    const float *emission;
    uint8_t emission_per_frame;

    /* frame_count bytes, nonzero where the mesh exists, or NULL for "present in every frame".
     * An absent mesh neither shoots, receives nor blocks; its results read 0. */
    const uint8_t *presence;

    /* Nonzero: the mesh shoots and receives light but blocks none, as Blender's lights and objects
     * with shadow ray visibility off do in Cycles. 0 (the default): it blocks light. */
    uint8_t casts_no_shadows;

    /* Nonzero: nothing blocks the light the mesh shoots, as a Blender area light with Cast Shadow
     * off in Cycles (the light it reaches still reflects on, and is blocked as usual). 0 (the
     * default): surfaces cast its shadows. */
    uint8_t shoots_unshadowed;
} animrad_mesh_desc;

/* Adds a mesh; on success *out_mesh_index (may be NULL) receives its index (0, 1, 2, ... in the
 * order of addition). Validates everything: counts, index ranges, NaN/Inf, negative values.
 * Degenerate (zero-area) triangles are kept out of shooting, receiving and occlusion and counted
 * as a warning. Fails with ANIMRAD_ERROR_STATE after a solve has started. On failure the scene is
 * unchanged and the message names the mesh and the offending element. */
ANIMRAD_API animrad_result animrad_scene_add_mesh(animrad_scene *scene, const animrad_mesh_desc *mesh,
                                                  uint32_t *out_mesh_index);

/* The number of meshes added so far. */
ANIMRAD_API uint32_t animrad_scene_mesh_count(const animrad_scene *scene);

/* Read-only view of mesh mesh_index as the scene stores it (pointers into the scene, valid while
 * the scene lives; reflectance values as clamped). Used to write scene files. */
ANIMRAD_API animrad_result animrad_scene_get_mesh(const animrad_scene *scene, uint32_t mesh_index,
                                                  animrad_mesh_desc *out_mesh);

typedef struct animrad_mesh_info {
    uint8_t is_static;              /* traced once for all frames */
    uint32_t receiver_count;        /* receivers after grouping corners (0 until the first solve) */
    uint32_t degenerate_triangles;  /* kept out of the solve */
    uint32_t clamped_reflectances;  /* face values clamped to ANIMRAD_MAX_REFLECTANCE */
} animrad_mesh_info;

/* Facts about mesh mesh_index derived while adding it. */
ANIMRAD_API animrad_result animrad_scene_get_mesh_info(const animrad_scene *scene, uint32_t mesh_index,
                                                       animrad_mesh_info *out_info);

/* ---------------------------------------------------------------------------------------------
 * Lights: point, spot and sun sources without area, and sets of distant lights (a sky or an
 * environment split into directions). Each shoots once, before any face, into every frame (a hard
 * shadow ray per receiver, per direction of a set).
 * ------------------------------------------------------------------------------------------- */
typedef enum animrad_light_type {
    ANIMRAD_LIGHT_POINT = 0, /* radiant intensity I: irradiance I cos(theta) / r^2 */
    ANIMRAD_LIGHT_SPOT = 1,  /* a point light limited to a cone around direction (spot_falloff) */
    ANIMRAD_LIGHT_SUN = 2,   /* parallel light from -direction: irradiance I cos(theta) */
    /* direction_count suns in one shot: sun i travels along direction i with intensity i. For a
     * world's light from every direction, one shot costs one ray per direction and receiver, and
     * one pass over the scene instead of direction_count. */
    ANIMRAD_LIGHT_DISTANT_SET = 3
} animrad_light_type;

/* How a spot's intensity varies inside its cone (before the blend at its edge). */
typedef enum animrad_spot_falloff {
    ANIMRAD_SPOT_FALLOFF_NONE = 0,  /* flat: I inside the cone */
    ANIMRAD_SPOT_FALLOFF_COSINE = 1 /* I times the cosine of the angle to the axis */
} animrad_spot_falloff;

typedef struct animrad_light_desc {
    const char *name; /* shown in messages; copied; NULL means "light N" */
    animrad_light_type type;
    /* Position (point, spot) and direction the light travels (spot, sun; normalised here):
     * 3 floats each, or frame_count * 3 when transform_per_frame. Unused ones may be NULL.
     * A distant set: direction_count * 3 floats of direction, fixed (transform_per_frame 0). */
    const float *position;
    const float *direction;
    uint8_t transform_per_frame;
    /* RGB intensity (>= 0, finite): 3 floats, or frame_count * 3 when intensity_per_frame.
     * A distant set: 3 per direction (direction_count * 3), or frame_count times that, frame-major. */
    const float *intensity;
    uint8_t intensity_per_frame;
    /* Spot only: full cone angle in radians (0, pi], and blend in [0, 1] (Blender's spot_blend:
     * smoothstep from the cone edge inwards over blend * (1 - cos(half angle))). */
    float spot_angle;
    float spot_blend;
    animrad_spot_falloff spot_falloff; /* spot only [none] */
    /* Distant set only: its directions, 1 .. ANIMRAD_MAX_DIRECTIONS; 0 for other types. */
    uint32_t direction_count;
    /* Nonzero: nothing blocks the light's rays, as a Blender light with Cast Shadow off in Cycles
     * (its light still reflects on). 0 (the default): surfaces cast its shadows. */
    uint8_t casts_no_shadows;
} animrad_light_desc;

/* The directions a light's arrays hold: direction_count for a distant set, 1 for the others. */
static inline uint32_t animrad_light_directions(const animrad_light_desc *light)
{
    return light->type == ANIMRAD_LIGHT_DISTANT_SET ? light->direction_count : 1;
}

/* Adds a light (validated like meshes: an unknown type, a spot_falloff of a spot or a
 * direction_count out of range, or a distant set with transform_per_frame, is
 * ANIMRAD_ERROR_INVALID_ARGUMENT naming the light); *out_light_index (may be NULL) receives its
 * index. */
ANIMRAD_API animrad_result animrad_scene_add_light(animrad_scene *scene, const animrad_light_desc *light,
                                                   uint32_t *out_light_index);
ANIMRAD_API uint32_t animrad_scene_light_count(const animrad_scene *scene);
/* Read-only view of a light as stored (pointers valid while the scene lives). */
ANIMRAD_API animrad_result animrad_scene_get_light(const animrad_scene *scene, uint32_t light_index,
                                                   animrad_light_desc *out_light);

/* ---------------------------------------------------------------------------------------------
 * Solving
 * ------------------------------------------------------------------------------------------- */
typedef enum animrad_mode {
    ANIMRAD_MODE_SIMULTANEOUS = 0, /* one shooter order for all frames (no flicker) */
    ANIMRAD_MODE_PER_FRAME = 1     /* each frame on its own with its own shooter order (baseline) */
} animrad_mode;

/* The residual of a frame: the largest, over the independent parts of the frame, of their unshot
 * power / their unshot power after the lights, and over the meshes, of a mesh's unshot power / the
 * share of its own light that power still adds (docs/ALGORITHM.md §11). A part is a set of meshes
 * that have exchanged light (a shot from one reached another); so a dim room beside a far brighter
 * one, with no light between them, converges to the same relative tolerance as the bright one, and
 * a room lit through its window by a far brighter outside converges to it too. While more than one
 * part holds light, the shooter order weighs each patch by its part's light and the ambient term is
 * each part's own; otherwise both are the paper's (largest unshot power over all frames). Once
 * every part is within the tolerance, the meshes not yet within it are shot. */

/* Progress callback: called after every shot with the fraction done (0..1, an estimate), the shots
 * so far and the current residual (largest over frames of the frame's residual, above).
 * Return nonzero to cancel: the solve returns ANIMRAD_ERROR_CANCELLED, the partial results stay
 * readable and the scene can be solved again. Called on the thread that called animrad_solve. */
typedef int (*animrad_progress_fn)(void *user_data, double fraction, uint64_t shots, double residual);

/* Options: initialise with animrad_options_init() (all defaults, given in brackets), then set
 * fields. struct_size tells the library which layout the caller was compiled against. */
typedef struct animrad_options {
    uint32_t struct_size;       /* sizeof(animrad_options), set by animrad_options_init() */
    animrad_mode mode;          /* [simultaneous] */
    uint64_t max_shots;         /* stop after this many shots (in per-frame mode: per frame)
                                   unless nothing is left to shoot or the tolerance is reached
                                   first [0 = no limit] */
    double tolerance;           /* stop when every frame's residual (above) <= tolerance
                                   [0 = ANIMRAD_DEFAULT_TOLERANCE when max_shots is 0,
                                   else no tolerance] */
    uint32_t samples;           /* shooter samples (visibility rays per receiver),
                                   1..ANIMRAD_MAX_SAMPLES [0 = ANIMRAD_DEFAULT_SAMPLES] */
    uint32_t threads;           /* worker threads, at most ANIMRAD_MAX_THREADS [0 = all cores];
                                   results do not depend on it */
    uint32_t seed;              /* rotates the stratified sample pattern [0] */
    uint32_t patch_faces;       /* most faces in one shooting patch, 1..ANIMRAD_MAX_PATCH_FACES:
                                   coplanar adjacent faces of one mesh and material shoot together,
                                   each face its own unshot radiance; a receiver near the patch
                                   takes it face by face, a far one as one source (exact form
                                   factor of its outline). Far fewer shots on finely subdivided
                                   scenes; 1 is single-face shooting
                                   [0 = ANIMRAD_DEFAULT_PATCH_FACES] */
    uint8_t ambient;            /* add the ambient term (Cohen et al. 1988) to results [off] */
    animrad_progress_fn progress; /* [none] */
    void *progress_user_data;
} animrad_options;

/* Zeroes *options (all defaults) and sets its struct_size. */
ANIMRAD_API void animrad_options_init(animrad_options *options);

/* A global face id: the mesh index in the high 32 bits, the face index in the low 32 bits. */
static inline uint64_t animrad_face_id(uint32_t mesh_index, uint32_t face_index)
{
    return ((uint64_t)mesh_index << 32) | face_index;
}

/* Solves every frame. options may be NULL (defaults); otherwise its struct_size must be
 * sizeof(animrad_options) (ANIMRAD_ERROR_INVALID_ARGUMENT). The scene needs at least one mesh. May
 * be called again (it starts from scratch each time). Returns ANIMRAD_OK, ANIMRAD_ERROR_CANCELLED
 * (partial results readable), or an error (no results, also none of an earlier solve), among them
 * ANIMRAD_ERROR_LIMIT when the memory estimate (below) exceeds animrad_memory_budget(). */
ANIMRAD_API animrad_result animrad_solve(animrad_scene *scene, const animrad_options *options);

/* ---------------------------------------------------------------------------------------------
 * Memory. A solve first estimates the bytes it will need: the scene's own copies, the receivers,
 * faces and patches, the per-frame solver state (receivers and faces times frames), the per-frame
 * shooter geometry and the ray tracing structures (one copy per frame of every mesh that is not
 * static). Receivers are counted as corners, so for smooth meshes the estimate is an upper bound;
 * the shot history (40 bytes per shot) is left out. When the estimate exceeds
 * animrad_memory_budget(), or a size overflows, animrad_solve refuses with ANIMRAD_ERROR_LIMIT
 * before allocating anything, and its message gives the estimate and names the mesh needing most.
 * The faces the first solve splits where a surface hangs just off them (docs/ALGORITHM.md §9b, at
 * most as many sub-triangles as the scene has triangles) are counted once it has found them: it
 * checks again before allocating the state that grows with them, and the scene's estimate counts
 * them from then on.
 * ------------------------------------------------------------------------------------------- */

/* The sizes of one mesh, as an animrad_mesh_desc would give them, for estimating without arrays. */
typedef struct animrad_mesh_counts {
    uint32_t vertex_count, triangle_count, corner_count, face_count;
    uint32_t largest_face_triangles; /* triangles of the face with the most [0: triangle_count] */
    uint8_t positions_per_frame;     /* positions and normals given per frame */
    uint8_t reflectance_per_frame;
    uint8_t has_emission;
    uint8_t emission_per_frame;
    uint8_t has_presence;            /* a presence array: traced per frame like a moving mesh */
} animrad_mesh_counts;

/* Estimates the bytes a solve of mesh_count meshes (meshes may be NULL when 0) and light_count
 * lights (a distant set counting as its direction_count) over frame_count frames with options
 * (NULL: defaults) needs, as animrad_solve does, and writes it to *out_bytes. Returns ANIMRAD_OK; ANIMRAD_ERROR_LIMIT when the faces, triangles or
 * corners of all meshes reach 2^32 or a size does not fit 64 bits (*out_bytes is then UINT64_MAX
 * for an overflow, else the estimate); ANIMRAD_ERROR_INVALID_ARGUMENT for a NULL out_bytes, NULL
 * meshes with a nonzero count, frame_count outside 1 .. ANIMRAD_MAX_FRAMES or options of another
 * struct_size. Allocates nothing. */
ANIMRAD_API animrad_result animrad_estimate_memory(uint32_t frame_count, const animrad_mesh_counts *meshes,
                                                   uint32_t mesh_count, uint32_t light_count,
                                                   const animrad_options *options, uint64_t *out_bytes);

/* The same for the meshes and lights added to scene (its largest faces found from its triangles,
 * with a scratch array of 4 bytes per face). Codes as animrad_estimate_memory, plus
 * ANIMRAD_ERROR_OUT_OF_MEMORY when the scratch array cannot be had. The scene's message is not
 * changed. */
ANIMRAD_API animrad_result animrad_scene_estimate_memory(const animrad_scene *scene, const animrad_options *options,
                                                         uint64_t *out_bytes);

/* The most bytes a solve may need: the machine's physical memory, or the process's address space
 * or data limit (RLIMIT_AS, RLIMIT_DATA) when lower. A solve beyond it would swap for hours or be
 * killed by the system, taking the host application with it. */
ANIMRAD_API uint64_t animrad_memory_budget(void);

/* ---------------------------------------------------------------------------------------------
 * Results and statistics (after animrad_solve returned ANIMRAD_OK or ANIMRAD_ERROR_CANCELLED).
 * A failed query writes the scene's message, so these take a non-const scene.
 * ------------------------------------------------------------------------------------------- */

/* Writes corner_count * 3 floats: the RGB outgoing radiance of every output corner of mesh
 * mesh_index in frame (emission + reflected, plus the ambient term when asked). out_count is the
 * capacity of out_rgb in floats and must be at least corner_count * 3. */
ANIMRAD_API animrad_result animrad_get_corner_radiance(animrad_scene *scene, uint32_t mesh_index,
                                                       uint32_t frame, float *out_rgb, size_t out_count);

/* The same for the incoming light of every output corner: the irradiance / pi falling on it (plus
 * the ambient term when asked), before its face's reflectance, what a renderer multiplies by a
 * texture's color per pixel. Where a corner's face has reflectance rho and emission E, its
 * radiance above is E + rho * this. Corners of an absent mesh, or of no triangle, read 0. */
ANIMRAD_API animrad_result animrad_get_corner_incoming(animrad_scene *scene, uint32_t mesh_index,
                                                       uint32_t frame, float *out_rgb, size_t out_count);

typedef struct animrad_stats {
    uint32_t struct_size;      /* sizeof(animrad_stats): set by the caller */
    uint64_t shots;            /* face shots (a simultaneous shot counts once) */
    uint64_t light_shots;      /* lights shot (a distant set counts once) */
    uint64_t rays;             /* visibility rays traced (a ray with a frame mask counts once) */
    uint64_t dynamic_rays;     /* rays that were tested against dynamic geometry */
    uint64_t form_factors;     /* receiver-shooter form factors evaluated */
    double residual;           /* final: largest over frames of the frame's residual */
    double seconds_build;      /* receivers, samples and Embree BVHs */
    double seconds_bvh;        /* of seconds_build: Embree's BVHs (0 when an earlier solve's are reused) */
    double seconds_visibility; /* ray queries */
    double seconds_form_factors;
    double seconds_bookkeeping; /* shooter choice, transfers, face updates */
    double seconds_total;
    uint32_t frames;
    uint32_t receivers;
    uint32_t faces;
    uint32_t threads;
    uint8_t cancelled;
} animrad_stats;

/* Copies the last solve's statistics. out_stats->struct_size must be sizeof(animrad_stats)
 * (ANIMRAD_ERROR_INVALID_ARGUMENT otherwise, and nothing is written). */
ANIMRAD_API animrad_result animrad_get_stats(animrad_scene *scene, animrad_stats *out_stats);

typedef struct animrad_shot_record {
    /* Global face id (animrad_face_id) of the shooter's first face. Mesh indices from
     * animrad_scene_mesh_count() on name the solver's own sub-faces of faces that a surface hangs
     * just off (docs/ALGORITHM.md §9b), in the scene's mesh order, one such mesh per mesh split. */
    uint64_t shooter;
    uint32_t frame;    /* per-frame mode: the frame shot; simultaneous: UINT32_MAX (all) */
    double seconds;    /* since the solve started, after this shot */
    double residual;   /* total unshot power over all frames after this shot */
    double relative;   /* largest over frames of the frame's residual after this shot */
} animrad_shot_record;

/* Copies up to capacity shot records (one per shot, in order) to out_records (may be NULL when
 * capacity is 0); *out_count receives the number of shots recorded. */
ANIMRAD_API animrad_result animrad_get_history(animrad_scene *scene, animrad_shot_record *out_records,
                                               size_t capacity, size_t *out_count);

/* ---------------------------------------------------------------------------------------------
 * Scene files (docs/scene-format.md): a versioned little-endian binary holding exactly what the
 * API takes, so a scene exported from Blender can be solved by the animrad CLI.
 * ------------------------------------------------------------------------------------------- */

/* Writes every mesh and light of the scene to path (replaced atomically: temporary file, rename). */
ANIMRAD_API animrad_result animrad_scene_write_file(animrad_scene *scene, const char *path);

/* Reads a scene file into a new scene. Every length is checked against the file size. On success
 * *out_scene owns the scene; on failure *out_scene is NULL and, when error_message is not NULL, a
 * message of at most error_capacity bytes (NUL included) is written there. */
ANIMRAD_API animrad_result animrad_scene_read_file(const char *path, animrad_scene **out_scene,
                                                   char *error_message, size_t error_capacity);

#ifdef __cplusplus
}
#endif

#endif /* ANIMRAD_H */
