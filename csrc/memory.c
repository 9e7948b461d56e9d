/*
 * The memory a solve needs, estimated from sizes alone before anything is allocated, and the
 * budget it must fit. On Linux an allocation rarely fails: memory is overcommitted and a process
 * that outgrows the machine is killed later, with the host application (Blender) and its unsaved
 * work. So a solve that cannot fit is refused up front (animrad_check_memory, called by
 * animrad_solve) with the estimate in its message.
 *
 * Every term is the count of an array times the size of its element in the solver's own structs
 * (csrc/solver/solver.h, ELEMENT below), so the estimate follows the allocations when they change;
 * only Embree's BVH is a measured constant. Every product and sum is checked and saturates, so no
 * hostile size can wrap around. docs/ALGORITHM.md §14.
 */
#define _DEFAULT_SOURCE /* sysconf(_SC_PHYS_PAGES) */

#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include "internal.h"
#include "solver/solver.h"
#include "util.h"

/* Embree's triangle primitives, BVH nodes and build scratch per triangle, with robust, high-quality
 * builds (measured order of magnitude; its vertex and index buffers are counted separately). */
#define EMBREE_BYTES_PER_TRIANGLE 128u
/* Each frame with dynamic geometry has its own Embree scene (csrc/visibility.c), at a cost of its
 * own whatever its size (measured with Embree 3: 9 KB a frame for a 48-triangle box moving over
 * 2000 frames; doubled for other Embree builds). */
#define EMBREE_BYTES_PER_FRAME_SCENE (18u << 10)
/* Embree's device and task scheduler and the pages of the worker threads' stacks that any solve
 * touches, whatever its size (measured with Embree 3: 2.6 MB above the process for a 258-receiver
 * room on 2 threads; doubled for other Embree builds), and their share per thread. */
#define SOLVE_FIXED_BYTES (4u << 20)
#define SOLVE_BYTES_PER_THREAD (512u << 10)
/* Indices into all meshes' faces, triangles and corners are 32 bits (csrc/solver/topology.c). */
#define MAX_TOTAL_ELEMENTS (UINT32_MAX - 1u)
/* The size of one element of the array `field` of struct `type`. */
#define ELEMENT(type, field) sizeof(*((type *)0)->field)

/* A saturating 64-bit byte count: once a term overflows, the total stays UINT64_MAX. */
typedef struct byte_count {
    uint64_t bytes;
    bool overflow;
} byte_count;

static uint64_t mul_checked(byte_count *c, uint64_t a, uint64_t b)
{
    if (b != 0 && a > UINT64_MAX / b) {
        c->overflow = true;
        return UINT64_MAX;
    }
    return a * b;
}

/* Adds a * b * d bytes. */
static void add_bytes(byte_count *c, uint64_t a, uint64_t b, uint64_t d)
{
    uint64_t term = mul_checked(c, mul_checked(c, a, b), d);
    if (c->overflow || term > UINT64_MAX - c->bytes) {
        c->overflow = true;
        c->bytes = UINT64_MAX;
        return;
    }
    c->bytes += term;
}

/* What an estimate needs from the options, with their defaults applied. */
typedef struct estimate_options {
    uint64_t samples, patch_faces, threads;
    uint64_t processes; /* sharing the solve (§13a): 1 alone */
    bool results_here;  /* this process receives the results (alone, or process 0 of a shared solve) */
} estimate_options;

static estimate_options resolve_options(const animrad_options *options)
{
    estimate_options o = {ANIMRAD_DEFAULT_SAMPLES, ANIMRAD_DEFAULT_PATCH_FACES, 0, 1, true};
    if (options) {
        o.samples = options->samples ? options->samples : ANIMRAD_DEFAULT_SAMPLES;
        o.patch_faces = options->patch_faces ? options->patch_faces : ANIMRAD_DEFAULT_PATCH_FACES;
        o.threads = options->threads;
    }
    if (o.threads == 0) {
        long processors = sysconf(_SC_NPROCESSORS_ONLN);
        o.threads = processors > 0 ? (uint64_t)processors : 1;
    }
    return o;
}

/* Totals over meshes for the terms shared by all of them. */
typedef struct scene_totals {
    uint64_t faces, triangles, corners, vertices;
    uint64_t largest_loop_vertices; /* boundary vertices of the largest shooting patch */
    bool dynamic; /* some mesh moves or comes and goes: an Embree scene and a shooter geometry a frame */
} scene_totals;

/* The scene's own copies of a mesh (csrc/scene.c). */
static void add_scene_copies(byte_count *c, const animrad_mesh_counts *m, uint64_t frames)
{
    uint64_t geo = m->positions_per_frame ? frames : 1;
    add_bytes(c, (uint64_t)m->vertex_count * geo, 3 * sizeof(float), 1);
    add_bytes(c, (uint64_t)m->corner_count * geo, 3 * sizeof(float), 1);
    add_bytes(c, m->face_count, m->reflectance_per_frame ? frames : 1, 3 * sizeof(float));
    if (m->has_emission)
        add_bytes(c, m->face_count, m->emission_per_frame ? frames : 1, 3 * sizeof(float));
    add_bytes(c, m->triangle_count, ELEMENT(mesh, triangle_vertices) * 3 + ELEMENT(mesh, triangle_corners) * 3 +
                                        ELEMENT(mesh, triangle_faces) + ELEMENT(mesh, triangle_valid), 1);
    if (m->has_presence)
        add_bytes(c, frames, ELEMENT(mesh, presence), 1);
}

/* The topology and the patches of a mesh (csrc/solver/topology.c, receivers.c, patches.c).
 * Receivers are counted as corners, an upper bound. */
static void add_topology(byte_count *c, const animrad_mesh_counts *m, uint64_t frames)
{
    uint64_t geo = m->positions_per_frame ? frames : 1;
    uint64_t C = m->corner_count, N = m->face_count, T = m->triangle_count;
    add_bytes(c, C, ELEMENT(mesh_solver, corner_receiver) + ELEMENT(mesh_solver, corner_face) +
                        ELEMENT(topology, face_corners) + geo * ELEMENT(mesh_solver, corner_area), 1);
    add_bytes(c, N, ELEMENT(topology, faces) + ELEMENT(topology, face_rho_max) + ELEMENT(topology, face_open) +
                        ELEMENT(topology, face_open_row) + geo * ELEMENT(mesh_solver, face_area),
              1);
    /* Open shares per frame: a moving mesh's faces (static faces near moving ones are not known yet). */
    if (geo > 1)
        add_bytes(c, N, frames, ELEMENT(topology, face_open_frames));
    add_bytes(c, T, ELEMENT(topology, face_tris), 1);
    add_bytes(c, C, ELEMENT(topology, receivers) + ELEMENT(topology, receiver_corners) +
                        ELEMENT(topology, receiver_slot_first) + ELEMENT(topology, receiver_static), 1);
    add_bytes(c, C, geo, 3 * ELEMENT(topology, receiver_point) + 3 * ELEMENT(topology, receiver_normal) +
                             ELEMENT(topology, receiver_offset));
    /* Patches: at most one per face, with their triangles and boundary loops. */
    add_bytes(c, N, ELEMENT(patch_set, patches) + ELEMENT(patch_set, faces) + ELEMENT(patch_set, face_patch) +
                        2 * ELEMENT(patch_set, nodes) + ELEMENT(patch_set, area_first) + geo * ELEMENT(patch_set, area),
              1);
    add_bytes(c, T, ELEMENT(patch_set, tris) + ELEMENT(patch_set, loop_sizes) + 3 * ELEMENT(patch_set, loop_vertices),
              1);
    add_bytes(c, N / REDUCTION_CHUNK + 1, ELEMENT(patch_set, chunk_first), 1);
}

/* A mesh's share of the solve state, the components and the shot buffers (csrc/solver/state.c). */
/* A process's share of n rows when several share the solve: n / processes and a quarter more for
 * the receivers on the edges between shares (a few percent measured, docs/BENCHMARKS.md). */
static uint64_t share_of(uint64_t n, const estimate_options *o)
{
    return o->processes == 1 ? n : (n / o->processes + 1) + (n / o->processes + 1) / 4;
}

static void add_solve_state(byte_count *c, const animrad_mesh_counts *m, uint64_t frames, const estimate_options *o)
{
    uint64_t C = m->corner_count, N = m->face_count;
    uint64_t shared_C = share_of(C, o), shared_N = share_of(N, o);
    add_bytes(c, N, o->samples, ELEMENT(solve_state, face_samples));
    add_bytes(c, shared_C, frames, 3 * ELEMENT(solve_state, gathered) + ELEMENT(shot_buffers, unoccluded) +
                                       3 * ELEMENT(shot_buffers, contrib));
    add_bytes(c, shared_C, ELEMENT(shot_buffers, receiver_uniform), 1);
    /* Patch powers are counted as if every face were a patch: an upper bound. */
    add_bytes(c, shared_N, frames, 3 * ELEMENT(solve_state, unshot) + 3 * ELEMENT(shot_buffers, face_energy) +
                                       ELEMENT(solve_state, patch_power));
    add_bytes(c, N, ELEMENT(solve_state, max_power), 1);
    add_bytes(c, N, (frames + 63) / 64, ELEMENT(solve_state, patch_frames)); /* the frames each patch shot into */
    add_bytes(c, shared_N, ELEMENT(shot_buffers, face_uniform), 1);
    if (o->processes > 1) {
        /* The share's maps (home, row and traced flag a receiver, row a face) and, on process 0, every
         * receiver's gathered light at the end, with its row. */
        add_bytes(c, C, 2 * ELEMENT(work_share, receiver_home) + 1, 1);
        add_bytes(c, N, ELEMENT(work_share, face_row) + ELEMENT(work_share, faces), 1);
        if (o->results_here) {
            add_bytes(c, C, frames, 3 * ELEMENT(solve_state, gathered));
            add_bytes(c, C, ELEMENT(solve_state, result_row), 1);
        }
    }
    add_bytes(c, N / REDUCTION_CHUNK + 1, frames,
              PARTIAL_SUMS * ELEMENT(solve_state, partial) + 3 * ELEMENT(shot_buffers, chunk_reflected));
    add_bytes(c, N / REDUCTION_CHUNK + 1, ELEMENT(solve_state, chunk_took), 1);
    add_bytes(c, frames, PARTIAL_SUMS * ELEMENT(components, mesh_unshot) + ELEMENT(components, mesh_initial) +
                             2 * ELEMENT(components, mesh_level) +
                             4 * ELEMENT(components, mesh_area) + 3 * ELEMENT(components, mesh_ambient), 1);
    add_bytes(c, ELEMENT(components, parent) + ELEMENT(components, weight) +
                     (COMPONENT_SUMS + 1) * ELEMENT(components, scratch), 1, 1);
}

/* Ray tracing: vertices, indices and the BVH, once for a static mesh, once per frame for any other
 * (csrc/visibility.c; the frames' own scenes are in add_shared_bytes). */
static void add_ray_tracing(byte_count *c, scene_totals *totals, const animrad_mesh_counts *m, uint64_t frames)
{
    bool dynamic = m->positions_per_frame || m->has_presence;
    totals->dynamic = totals->dynamic || dynamic;
    uint64_t copies = dynamic ? frames : 1;
    add_bytes(c, copies, m->vertex_count, 3 * sizeof(float));
    add_bytes(c, copies, m->triangle_count, 3 * sizeof(unsigned) + EMBREE_BYTES_PER_TRIANGLE);
}

/* The bytes of one mesh that grow with its own sizes (and with the frames it is given for). */
static void add_mesh_bytes(byte_count *c, scene_totals *totals, const animrad_mesh_counts *m, uint64_t frames,
                           const estimate_options *o, bool traced)
{
    add_scene_copies(c, m, frames);
    add_topology(c, m, frames);
    add_solve_state(c, m, frames, o);
    if (traced)
        add_ray_tracing(c, totals, m, frames);
    uint64_t T = m->triangle_count;
    totals->faces += m->face_count;
    totals->triangles += T;
    totals->corners += m->corner_count;
    totals->vertices += m->vertex_count;
    uint64_t face_triangles = m->largest_face_triangles ? m->largest_face_triangles : T;
    uint64_t patch_triangles = mul_checked(c, face_triangles, o->patch_faces);
    uint64_t loop_vertices = 3 * (patch_triangles < T ? patch_triangles : T);
    if (loop_vertices > totals->largest_loop_vertices)
        totals->largest_loop_vertices = loop_vertices;
}

/* The bytes shared by all meshes: build scratch, per-frame state, per-thread state. */
static void add_shared_bytes(byte_count *c, const scene_totals *totals, uint64_t frames, uint64_t lights,
                             const estimate_options *o)
{
    /* Build scratch, the largest at one time: a patch's boundary edges and the faces around each
     * vertex (patches.c); the receivers' centroids and the corners around each vertex (receivers.c). */
    add_bytes(c, totals->triangles, 3 * 12 /* directed edges */ + 3 * sizeof(uint32_t), 1);
    add_bytes(c, totals->corners, 4 * sizeof(double) + 2 * sizeof(uint32_t), 1);
    add_bytes(c, totals->vertices, 2 * sizeof(uint32_t), 1);
    /* Per frame: residuals, areas and reflectance averages, the shot's frames, radiance and scale,
     * and one shooter geometry with its outline and samples. */
    add_bytes(c, frames, ELEMENT(solve_state, residual) + ELEMENT(solve_state, initial) +
                             3 * ELEMENT(solve_state, unshot_sum) + ELEMENT(solve_state, area_total) +
                             3 * ELEMENT(solve_state, rho_average) + 2 * ELEMENT(solve_state, relative) +
                             ELEMENT(shot_buffers, active_frames) + ELEMENT(shot_buffers, frame_mask) +
                             ELEMENT(shot_buffers, frame_slot) + ELEMENT(shot_buffers, link_frames) +
                             ELEMENT(shot_buffers, link_mask) + ELEMENT(shot_buffers, link_slot) +
                             3 * ELEMENT(shot_buffers, shot_radiance) + 3 * ELEMENT(shot_buffers, shot_power) +
                             ELEMENT(shot_buffers, shooter), 1);
    /* The shooting patch's tree nodes (2 per face) per frame: radiance and power centres. */
    uint64_t nodes = 2 * (o->patch_faces < totals->faces ? o->patch_faces : totals->faces);
    add_bytes(c, frames, nodes, 3 * ELEMENT(shot_buffers, node_radiance) + 9 * ELEMENT(shot_buffers, node_centroid));
    /* The reduction chunks cut by work rather than by count: fewer than 2 * REDUCTION_SHARES (each
     * such chunk and the patch after it hold more than 1 / REDUCTION_SHARES of the work), and no
     * more than the faces. */
    uint64_t work_cut = totals->faces < 2 * REDUCTION_SHARES ? totals->faces : 2 * REDUCTION_SHARES;
    add_bytes(c, work_cut, frames, PARTIAL_SUMS * ELEMENT(solve_state, partial) + 3 * ELEMENT(shot_buffers, chunk_reflected));
    add_bytes(c, work_cut, ELEMENT(solve_state, chunk_took), 1);
    /* The shooter's geometry: per frame when a mesh moves, else once. */
    uint64_t shooter_frames = totals->dynamic ? frames : 1;
    add_bytes(c, shooter_frames, totals->largest_loop_vertices, 3 * ELEMENT(shooter_frame, loop_points));
    add_bytes(c, shooter_frames, nodes, 3 * ELEMENT(shooter_frame, node_center) + ELEMENT(shooter_frame, node_radius) +
                                            ELEMENT(shooter_frame, node_area) + 3 * ELEMENT(shooter_frame, node_normal));
    add_bytes(c, shooter_frames, mul_checked(c, o->patch_faces, o->samples),
              3 * ELEMENT(shooter_frame, points) + 3 * ELEMENT(shooter_frame, normals) +
                  3 * ELEMENT(shooter_frame, targets));
    /* Per thread: the rays of one receiver's cut and what got through per frame, frame masks of a
     * packet, of one frame and of a split node's frames, and polygon scratch. */
    add_bytes(c, o->threads, mul_checked(c, nodes, frames), ELEMENT(thread_state, visible));
    add_bytes(c, o->threads, mul_checked(c, nodes, link_run_capacity((uint32_t)frames)), ELEMENT(thread_state, cut_pool));
    add_bytes(c, o->threads, frames, (VISIBILITY_PACKET + 2) * sizeof(uint64_t) + ELEMENT(thread_state, split_seen) +
                                              ELEMENT(thread_state, cut_values));
    add_bytes(c, o->threads, totals->largest_loop_vertices, 9 * ELEMENT(thread_state, polygon_scratch));
    add_bytes(c, o->threads, mul_checked(c, nodes, o->samples),
              ELEMENT(thread_state, weights) + ELEMENT(thread_state, ray_sample));
    add_bytes(c, o->threads, nodes, ELEMENT(thread_state, cut) + ELEMENT(thread_state, cut_factor) +
                                        ELEMENT(thread_state, cut_weight) + ELEMENT(thread_state, cut_entries));
    /* The links a simultaneous solve keeps (§10b) are not here: they take what their own budget
     * allows, and a traced shot needs none of them. */
    add_bytes(c, lights, frames, 48); /* the scene's copies of per-frame light values: 4 vectors of 3 floats */
    /* A distant set's rays per receiver and thread: at most one per light value (direction). */
    add_bytes(c, o->threads, mul_checked(c, lights, frames), ELEMENT(thread_state, visible));
    add_bytes(c, o->threads, lights, ELEMENT(thread_state, weights) + 3 * ELEMENT(thread_state, targets));
    add_bytes(c, totals->dynamic ? frames : 0, EMBREE_BYTES_PER_FRAME_SCENE, 1);
    add_bytes(c, SOLVE_FIXED_BYTES, 1, 1);
    add_bytes(c, o->threads, SOLVE_BYTES_PER_THREAD, 1);
}

static animrad_result finish_estimate(const byte_count *c, const scene_totals *totals, uint64_t *out_bytes)
{
    *out_bytes = c->overflow ? UINT64_MAX : c->bytes;
    bool too_many = totals->faces > MAX_TOTAL_ELEMENTS || totals->triangles > MAX_TOTAL_ELEMENTS ||
                    totals->corners > MAX_TOTAL_ELEMENTS;
    return c->overflow || too_many ? ANIMRAD_ERROR_LIMIT : ANIMRAD_OK;
}

animrad_result animrad_estimate_memory(uint32_t frame_count, const animrad_mesh_counts *meshes, uint32_t mesh_count,
                                       uint32_t light_count, const animrad_options *options, uint64_t *out_bytes)
{
    if (!out_bytes || (!meshes && mesh_count > 0) || frame_count < 1 || frame_count > ANIMRAD_MAX_FRAMES ||
        !animrad_options_size_ok(options))
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    estimate_options o = resolve_options(options);
    byte_count c = {0, false};
    scene_totals totals = {0, 0, 0, 0, 0, false};
    for (uint32_t i = 0; i < mesh_count; i++)
        add_mesh_bytes(&c, &totals, &meshes[i], frame_count, &o, true);
    add_shared_bytes(&c, &totals, frame_count, light_count, &o);
    return finish_estimate(&c, &totals, out_bytes);
}

/* The counts of a stored mesh; its largest face is found with scratch (4 bytes per face). */
static void mesh_counts(const mesh *m, uint32_t *scratch, animrad_mesh_counts *out)
{
    const animrad_mesh_desc *d = &m->desc;
    *out = (animrad_mesh_counts){
        .vertex_count = d->vertex_count, .triangle_count = d->triangle_count, .corner_count = d->corner_count,
        .face_count = d->face_count, .positions_per_frame = d->positions_per_frame,
        .reflectance_per_frame = d->reflectance_per_frame, .has_emission = d->emission != NULL,
        .emission_per_frame = d->emission_per_frame, .has_presence = d->presence != NULL};
    for (uint32_t f = 0; f < d->face_count; f++)
        scratch[f] = 0;
    for (uint32_t t = 0; t < d->triangle_count; t++) {
        uint32_t count = ++scratch[d->triangle_faces[t]];
        if (count > out->largest_face_triangles)
            out->largest_face_triangles = count;
    }
}

/* Estimates the scene; with largest_mesh, also the index of the mesh whose own bytes are most. */
static animrad_result estimate_scene(const animrad_scene *scene, const animrad_options *options,
                                     const animrad_distribution *distribution, uint64_t *out_bytes,
                                     uint32_t *largest_mesh, uint64_t *largest_bytes)
{
    /* The scene's meshes and, once the solver is built, the split meshes after them
     * (csrc/solver/gap_split.c), which are not traced. */
    const mesh *meshes = scene->solver ? scene->solver->topology.scene_meshes : scene->meshes;
    uint32_t most_faces = 1, mesh_count = scene->solver ? scene->solver->topology.mesh_count : scene->mesh_count;
    for (uint32_t i = 0; i < mesh_count; i++)
        if (meshes[i].desc.face_count > most_faces)
            most_faces = meshes[i].desc.face_count;
    uint32_t *scratch = animrad_calloc(most_faces, sizeof *scratch);
    if (!scratch)
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    estimate_options o = resolve_options(options);
    if (distribution) {
        o.processes = distribution->size;
        o.results_here = distribution->rank == 0;
    }
    byte_count c = {0, false};
    scene_totals totals = {0, 0, 0, 0, 0, false};
    if (largest_mesh) {
        *largest_mesh = 0;
        *largest_bytes = 0;
    }
    for (uint32_t i = 0; i < mesh_count; i++) {
        animrad_mesh_counts counts;
        mesh_counts(&meshes[i], scratch, &counts);
        uint64_t before = c.bytes;
        add_mesh_bytes(&c, &totals, &counts, scene->frame_count, &o, i < scene->mesh_count);
        if (largest_mesh && i < scene->mesh_count && c.bytes - before > *largest_bytes) {
            *largest_mesh = i;
            *largest_bytes = c.bytes - before;
        }
    }
    free(scratch);
    uint64_t light_values = 0; /* a distant set counts as its directions */
    for (uint32_t i = 0; i < scene->light_count; i++)
        light_values += animrad_light_directions(&scene->lights[i].desc);
    add_shared_bytes(&c, &totals, scene->frame_count, light_values, &o);
    return finish_estimate(&c, &totals, out_bytes);
}

animrad_result animrad_scene_estimate_memory(const animrad_scene *scene, const animrad_options *options,
                                             uint64_t *out_bytes)
{
    if (!scene || !out_bytes || !animrad_options_size_ok(options))
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    return estimate_scene(scene, options, NULL, out_bytes, NULL, NULL);
}

static uint64_t lower_limit(uint64_t budget, int resource)
{
    struct rlimit limit;
    if (getrlimit(resource, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur < budget)
        return (uint64_t)limit.rlim_cur;
    return budget;
}

uint64_t animrad_memory_budget(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
    uint64_t budget = pages > 0 && page_size > 0 ? (uint64_t)pages * (uint64_t)page_size : UINT64_MAX;
    return lower_limit(lower_limit(budget, RLIMIT_AS), RLIMIT_DATA);
}

static double gigabytes(uint64_t bytes)
{
    return (double)bytes / 1e9;
}

animrad_result animrad_check_memory(animrad_scene *scene, const animrad_options *options,
                                    const animrad_distribution *distribution)
{
    uint64_t bytes = 0, largest_bytes = 0;
    uint32_t largest = 0;
    animrad_result result = estimate_scene(scene, options, distribution, &bytes, &largest, &largest_bytes);
    if (result == ANIMRAD_ERROR_OUT_OF_MEMORY) {
        animrad_set_error(scene, "out of memory while estimating the memory of the solve");
        return result;
    }
    const char *name = scene->mesh_count ? scene->meshes[largest].name : "";
    if (result == ANIMRAD_ERROR_LIMIT) {
        if (bytes == UINT64_MAX)
            animrad_set_error(scene, "the memory a solve of %u frames needs does not fit 64 bits (mesh '%s' needs the "
                                     "most)", scene->frame_count, name);
        else
            animrad_set_error(scene, "the meshes have 2^32 or more faces, triangles or corners in all, more than the "
                                     "solver indexes (mesh '%s' is the largest)", name);
        return result;
    }
    uint64_t budget = animrad_memory_budget();
    if (bytes > budget) {
        animrad_set_error(scene, "a solve of %u frames needs about %.1f GB (estimate: %llu bytes), more than the "
                                 "memory budget of %.1f GB (physical memory or the process's limit); mesh '%s' "
                                 "needs the most (%.1f GB): solve fewer frames or simplify it",
                          scene->frame_count, gigabytes(bytes), (unsigned long long)bytes, gigabytes(budget), name,
                          gigabytes(largest_bytes));
        return ANIMRAD_ERROR_LIMIT;
    }
    return ANIMRAD_OK;
}
