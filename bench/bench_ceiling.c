/* bench_ceiling: the solver's ray rate against the Embree packet ceiling on the same rays.
 *
 *   bench_ceiling SCENE.animrad [--shots S] [--samples K] [--patch-faces P] [--threads T]
 *                 [--repeats R] [--max-rays N]
 *   bench_ceiling SCENE.animrad --memory-only 1
 *
 * 1. Solves once (S shots) recording every packet the solver hands to visibility_trace: one
 *    receiver origin, up to 16 shooter sample targets and the frame mask (the first N rays).
 * 2. Solves R more times without recording: the solver's own ray rate (rays over the shot loop,
 *    and rays over the time spent in ray queries).
 * 3. Replays the recorded packets R times through the library's visibility_trace (static scene,
 *    then the frame scenes of the rays' frames; with the rays past the static scene and their
 *    frame-scene queries) and through plain rtcOccluded16 on one Embree scene holding every mesh as
 *    in frame 0 (no masks): the ceiling, what a packet query of the same rays costs when there is
 *    only one frame.
 * Everything runs in one process with T threads and prints one JSON line (medians of R).
 * --memory-only: builds the library's Embree scenes and prints how much resident memory they took,
 * and animrad_scene_estimate_memory's estimate for a solve with the given options.
 *
 * The program compiles the library's sources and is linked with --wrap=visibility_trace, so the
 * solver's calls come here first; the solver is not changed. */
#define _POSIX_C_SOURCE 200809L /* sysconf */

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "animrad.h"
#include "embree_compat.h"
#include "internal.h"
#include "visibility.h"

void __real_visibility_trace(const visibility *v, visibility_query *q, const float origin[3],
                             const float (*targets)[3], uint32_t count, const uint64_t *frames);
void __wrap_visibility_trace(const visibility *v, visibility_query *q, const float origin[3],
                             const float (*targets)[3], uint32_t count, const uint64_t *frames);

typedef struct packet {
    float origin[3];
    uint32_t count;
    float targets[VISIBILITY_PACKET][3];
    size_t mask_offset; /* into the recording's masks */
} packet;

/* One thread's recording; merged after the solve (the order of packets does not matter). */
typedef struct recording {
    packet *packets;
    size_t packet_count, packet_capacity;
    uint64_t *masks;
    size_t mask_count, mask_capacity;
    uint32_t mask_words;
    int failed; /* out of memory: the run reports it rather than replaying a partial set silently */
} recording;

enum { MAX_RECORDING_THREADS = 64 };
static recording thread_recordings[MAX_RECORDING_THREADS];
static int recording_on;
static uint64_t recorded_rays, ray_budget;

static int grow(void **array, size_t *capacity, size_t needed, size_t element)
{
    if (needed <= *capacity)
        return 1;
    size_t next = *capacity ? 2 * *capacity : 4096;
    while (next < needed)
        next *= 2;
    void *grown = realloc(*array, next * element);
    if (!grown)
        return 0;
    *array = grown;
    *capacity = next;
    return 1;
}

static void record_packet(visibility_query *q, const float origin[3], const float (*targets)[3], uint32_t count,
                          const uint64_t *frames)
{
    uint64_t before;
#pragma omp atomic capture
    {
        before = recorded_rays;
        recorded_rays += count;
    }
    int thread = omp_get_thread_num();
    if (before >= ray_budget || thread >= MAX_RECORDING_THREADS)
        return;
    recording *r = &thread_recordings[thread];
    r->mask_words = q->mask_words;
    if (!grow((void **)&r->packets, &r->packet_capacity, r->packet_count + 1, sizeof *r->packets) ||
        !grow((void **)&r->masks, &r->mask_capacity, r->mask_count + q->mask_words, sizeof *r->masks)) {
        r->failed = 1;
        return;
    }
    packet *p = &r->packets[r->packet_count++];
    memcpy(p->origin, origin, sizeof p->origin);
    p->count = count;
    memcpy(p->targets, targets, count * sizeof targets[0]);
    p->mask_offset = r->mask_count;
    memcpy(r->masks + r->mask_count, frames, q->mask_words * sizeof *frames);
    r->mask_count += q->mask_words;
}

void __wrap_visibility_trace(const visibility *v, visibility_query *q, const float origin[3],
                             const float (*targets)[3], uint32_t count, const uint64_t *frames)
{
    if (recording_on)
        record_packet(q, origin, targets, count, frames);
    __real_visibility_trace(v, q, origin, targets, count, frames);
}

/* Every thread's packets in one array, with their masks. */
typedef struct replay_set {
    packet *packets;
    size_t count;
    uint64_t *masks;
    uint64_t rays;
} replay_set;

static int merge_recordings(replay_set *set)
{
    size_t packets = 0, masks = 0;
    for (int t = 0; t < MAX_RECORDING_THREADS; t++) {
        if (thread_recordings[t].failed)
            return 0;
        packets += thread_recordings[t].packet_count;
        masks += thread_recordings[t].mask_count;
    }
    set->packets = malloc((packets ? packets : 1) * sizeof *set->packets);
    set->masks = malloc((masks ? masks : 1) * sizeof *set->masks);
    if (!set->packets || !set->masks)
        return 0;
    set->count = 0;
    set->rays = 0;
    size_t mask_base = 0;
    for (int t = 0; t < MAX_RECORDING_THREADS; t++) {
        recording *r = &thread_recordings[t];
        for (size_t i = 0; i < r->packet_count; i++) {
            packet *p = &set->packets[set->count++];
            *p = r->packets[i];
            p->mask_offset += mask_base;
            set->rays += p->count;
        }
        memcpy(set->masks + mask_base, r->masks, r->mask_count * sizeof *r->masks);
        mask_base += r->mask_count;
        free(r->packets);
        free(r->masks);
        memset(r, 0, sizeof *r);
    }
    return 1;
}

/* One Embree scene with every mesh present in frame 0, at its frame-0 positions: the geometry a
 * single-frame solve would trace, built the way visibility.c builds its scenes. */
static RTCScene build_plain_scene(RTCDevice device, const animrad_scene *scene)
{
    RTCScene plain = rtcNewScene(device);
    rtcSetSceneFlags(plain, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(plain, RTC_BUILD_QUALITY_HIGH);
    for (uint32_t m = 0; m < animrad_scene_mesh_count(scene); m++) {
        animrad_mesh_desc desc;
        animrad_scene_get_mesh(scene, m, &desc);
        if (desc.presence && !desc.presence[0])
            continue;
        RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        float *vertices = rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                  3 * sizeof(float), desc.vertex_count);
        unsigned *indices = rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                    3 * sizeof(unsigned), desc.triangle_count);
        memcpy(vertices, desc.positions, (size_t)desc.vertex_count * 3 * sizeof(float));
        memcpy(indices, desc.triangle_vertices, (size_t)desc.triangle_count * 3 * sizeof(unsigned));
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(plain, geometry);
        rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(plain);
    return plain;
}

/* The packet of visibility_trace without frames: one origin, up to 16 segments. */
static uint64_t trace_plain(RTCScene plain, const packet *p)
{
    struct RTCRay16 rays __attribute__((aligned(64)));
    int valid[VISIBILITY_PACKET] __attribute__((aligned(64)));
    for (uint32_t i = 0; i < VISIBILITY_PACKET; i++) {
        uint32_t k = i < p->count ? i : 0;
        valid[i] = i < p->count ? -1 : 0;
        rays.org_x[i] = p->origin[0];
        rays.org_y[i] = p->origin[1];
        rays.org_z[i] = p->origin[2];
        rays.dir_x[i] = p->targets[k][0] - p->origin[0];
        rays.dir_y[i] = p->targets[k][1] - p->origin[1];
        rays.dir_z[i] = p->targets[k][2] - p->origin[2];
        rays.tnear[i] = 0.0f;
        rays.tfar[i] = 1.0f;
        rays.time[i] = 0.0f;
        rays.mask[i] = 0xFFFFFFFFu;
        rays.id[i] = i;
        rays.flags[i] = 0;
    }
    embree_query query;
    embree_query_init_coherent(&query);
    embree_occluded16(valid, plain, &query, &rays);
    uint64_t blocked = 0;
    for (uint32_t i = 0; i < p->count; i++)
        blocked += rays.tfar[i] < 0;
    return blocked;
}

static double replay_plain(RTCScene plain, const replay_set *set, uint32_t threads, uint64_t *blocked)
{
    uint64_t total = 0;
    double start = omp_get_wtime();
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) reduction(+ : total)
    for (size_t i = 0; i < set->count; i++)
        total += trace_plain(plain, &set->packets[i]);
    *blocked = total;
    return omp_get_wtime() - start;
}

/* The replay's counters: rays past the static scene, and the rays times frames queried in the
 * frames' scenes (visibility_query). */
typedef struct replay_counts {
    uint64_t dynamic_rays, frame_queries;
} replay_counts;

static double replay_library(const visibility *v, const replay_set *set, uint32_t frames, uint32_t threads,
                             int *ok, replay_counts *counts)
{
    double seconds = 0;
    *ok = 1;
    *counts = (replay_counts){0};
#pragma omp parallel num_threads(threads)
    {
        visibility_query q;
        int ready = visibility_query_init(&q, frames) == ANIMRAD_OK;
        if (!ready) {
#pragma omp atomic write
            *ok = 0;
        }
#pragma omp barrier
#pragma omp single
        seconds = omp_get_wtime();
#pragma omp for schedule(dynamic, 256)
        for (size_t i = 0; i < set->count; i++) {
            const packet *p = &set->packets[i];
            if (ready)
                __real_visibility_trace(v, &q, p->origin, (const float(*)[3])p->targets, p->count,
                                        set->masks + p->mask_offset);
        }
#pragma omp single
        seconds = omp_get_wtime() - seconds;
#pragma omp atomic
        counts->dynamic_rays += q.dynamic_rays;
#pragma omp atomic
        counts->frame_queries += q.frame_queries;
        visibility_query_free(&q);
    }
    return seconds;
}

/* Resident memory of this process in bytes (Linux /proc), 0 when unknown. */
static uint64_t resident_bytes(void)
{
    FILE *file = fopen("/proc/self/statm", "r");
    unsigned long long size = 0, resident = 0;
    if (!file)
        return 0;
    if (fscanf(file, "%llu %llu", &size, &resident) != 2)
        resident = 0;
    fclose(file);
    return (uint64_t)resident * (uint64_t)sysconf(_SC_PAGESIZE);
}

/* The resident memory the library's Embree scenes take (built first, before anything else grows),
 * and the library's own estimate of a solve's memory with these options. */
static int print_bvh_memory(animrad_scene *scene, const animrad_options *options)
{
    uint64_t before = resident_bytes(), estimate = 0;
    visibility *v = NULL;
    char error[512] = "";
    if (visibility_build(scene->meshes, scene->mesh_count, scene->frame_count, options->threads, &v, error,
                         sizeof error) != ANIMRAD_OK ||
        animrad_scene_estimate_memory(scene, options, &estimate) != ANIMRAD_OK) {
        fprintf(stderr, "bench_ceiling: %s\n", error[0] ? error : animrad_scene_last_error(scene));
        visibility_destroy(v);
        return 1;
    }
    uint64_t after = resident_bytes();
    printf("{\"bvh_bytes\": %llu, \"estimate_bytes\": %llu}\n", (unsigned long long)(after > before ? after - before : 0),
           (unsigned long long)estimate);
    visibility_destroy(v);
    return 0;
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *values, uint32_t count)
{
    qsort(values, count, sizeof *values, compare_doubles);
    return count % 2 ? values[count / 2] : 0.5 * (values[count / 2 - 1] + values[count / 2]);
}

enum { MAX_REPEATS = 64 };

int main(int argc, char **argv)
{
    if (argc < 2 || argv[1][0] == '-') {
        fprintf(stderr, "usage: bench_ceiling SCENE.animrad [--shots S] [--samples K] [--patch-faces P] "
                        "[--threads T] [--repeats R] [--max-rays N]\n");
        return 2;
    }
    const char *path = argv[1];
    animrad_options options = {.struct_size = sizeof options, .max_shots = 50, .threads = 2};
    uint32_t repeats = 3;
    int memory_only = 0;
    ray_budget = 20000000;
    for (int i = 2; i + 1 < argc; i += 2) {
        unsigned long long value = strtoull(argv[i + 1], NULL, 10);
        if (!strcmp(argv[i], "--shots"))
            options.max_shots = value;
        else if (!strcmp(argv[i], "--samples"))
            options.samples = (uint32_t)value;
        else if (!strcmp(argv[i], "--patch-faces"))
            options.patch_faces = (uint32_t)value;
        else if (!strcmp(argv[i], "--threads"))
            options.threads = (uint32_t)value;
        else if (!strcmp(argv[i], "--repeats"))
            repeats = (uint32_t)value;
        else if (!strcmp(argv[i], "--max-rays"))
            ray_budget = value;
        else if (!strcmp(argv[i], "--memory-only"))
            memory_only = value != 0;
        else {
            fprintf(stderr, "bench_ceiling: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (repeats < 1 || repeats > MAX_REPEATS || options.threads < 1) {
        fprintf(stderr, "bench_ceiling: --repeats is 1..%d and --threads at least 1\n", MAX_REPEATS);
        return 2;
    }
    animrad_scene *scene = NULL;
    char message[1024];
    if (animrad_scene_read_file(path, &scene, message, sizeof message) != ANIMRAD_OK) {
        fprintf(stderr, "bench_ceiling: %s\n", message);
        return 1;
    }
    if (memory_only) {
        int status = print_bvh_memory(scene, &options);
        animrad_scene_destroy(scene);
        return status;
    }

    recording_on = 1;
    animrad_result result = animrad_solve(scene, &options);
    recording_on = 0;
    double shot_seconds[MAX_REPEATS], query_seconds[MAX_REPEATS], library_seconds[MAX_REPEATS],
        plain_seconds[MAX_REPEATS];
    animrad_stats stats = {.struct_size = sizeof stats};
    for (uint32_t r = 0; result == ANIMRAD_OK && r < repeats; r++) {
        result = animrad_solve(scene, &options);
        animrad_get_stats(scene, &stats);
        shot_seconds[r] = stats.seconds_total - stats.seconds_build;
        query_seconds[r] = stats.seconds_visibility;
    }
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "bench_ceiling: %s\n", animrad_scene_last_error(scene));
        animrad_scene_destroy(scene);
        return 1;
    }
    replay_set set;
    if (!merge_recordings(&set)) {
        fprintf(stderr, "bench_ceiling: out of memory recording the rays (lower --max-rays)\n");
        animrad_scene_destroy(scene);
        return 1;
    }

    visibility *v = NULL;
    char error[512] = "";
    result = visibility_build(scene->meshes, scene->mesh_count, scene->frame_count, options.threads, &v, error,
                              sizeof error);
    char config[64];
    snprintf(config, sizeof config, "verbose=0,threads=%u", options.threads);
    RTCDevice device = rtcNewDevice(config);
    RTCScene plain = device ? build_plain_scene(device, scene) : NULL;
    if (result != ANIMRAD_OK || !plain) {
        fprintf(stderr, "bench_ceiling: building the Embree scenes failed: %s\n", error);
        animrad_scene_destroy(scene);
        return 1;
    }
    uint64_t blocked = 0;
    int ok = 1;
    replay_counts counts;
    for (uint32_t r = 0; ok && r < repeats; r++) {
        library_seconds[r] = replay_library(v, &set, stats.frames, options.threads, &ok, &counts);
        plain_seconds[r] = replay_plain(plain, &set, options.threads, &blocked);
    }
    if (!ok) {
        fprintf(stderr, "bench_ceiling: out of memory for the replay queries\n");
        return 1;
    }
    uint32_t triangles = 0;
    for (uint32_t m = 0; m < animrad_scene_mesh_count(scene); m++) {
        animrad_mesh_desc desc;
        animrad_scene_get_mesh(scene, m, &desc);
        triangles += desc.triangle_count;
    }
    double shots_s = median(shot_seconds, repeats), queries_s = median(query_seconds, repeats),
           library_s = median(library_seconds, repeats), plain_s = median(plain_seconds, repeats);
    double replay_rays = (double)set.rays, solver_rays = (double)stats.rays;
    printf("{\"scene\": \"%s\", \"triangles\": %u, \"frames\": %u, \"faces\": %u, \"receivers\": %u, "
           "\"threads\": %u, \"shots\": %llu, \"repeats\": %u, \"solver_rays\": %llu, \"solver_seconds_shots\": %.6f, "
           "\"solver_seconds_queries\": %.6f, \"solver_rate_shots\": %.0f, \"solver_rate_queries\": %.0f, "
           "\"replay_rays\": %llu, \"replay_packets\": %zu, \"replay_blocked\": %llu, \"replay_dynamic_rays\": %llu, "
           "\"replay_frame_queries\": %llu, \"library_seconds\": %.6f, "
           "\"library_rate\": %.0f, \"ceiling_seconds\": %.6f, \"ceiling_rate\": %.0f}\n",
           path, triangles, stats.frames, stats.faces, stats.receivers, stats.threads,
           (unsigned long long)stats.shots, repeats, (unsigned long long)stats.rays, shots_s, queries_s,
           solver_rays / shots_s, solver_rays / queries_s, (unsigned long long)set.rays, set.count,
           (unsigned long long)blocked, (unsigned long long)counts.dynamic_rays,
           (unsigned long long)counts.frame_queries, library_s, replay_rays / library_s, plain_s, replay_rays / plain_s);
    free(set.packets);
    free(set.masks);
    rtcReleaseScene(plain);
    rtcReleaseDevice(device);
    visibility_destroy(v);
    animrad_scene_destroy(scene);
    return 0;
}
