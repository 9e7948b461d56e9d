/*
 * Limits and hostile-but-valid input: every size the API refuses is refused with its documented
 * code and a message and without a huge allocation, and inputs the API accepts never crash or hang.
 *
 * Cases that could crash or hang run in a child process (fork) with an alarm, so one failure is
 * reported by name and the others still run. The parent never solves before forking: a child of a
 * process that has started OpenMP threads may deadlock.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "animrad.h"
#include "test_util.h"

#define CASE_SECONDS 60u
/* Address space of the child in the scene file cases: a reader that tried to allocate what a
 * hostile header claims would fail with out of memory instead of the expected format error. */
#define READER_ADDRESS_SPACE (512u << 20)

/* Runs case_fn in a child process; a signal (crash, abort, alarm = hang) or a failed check fails. */
static void run_isolated(const char *name, void (*case_fn)(void))
{
    fflush(NULL);
    pid_t child = fork();
    if (child < 0) {
        fprintf(stderr, "%s: fork failed\n", name);
        test_failures++;
        return;
    }
    if (child == 0) {
        test_failures = 0; /* the parent's count so far is the parent's to report */
        alarm(CASE_SECONDS);
        case_fn();
        fflush(NULL);
        _exit(test_failures ? 1 : 0);
    }
    int status = 0;
    if (waitpid(child, &status, 0) != child) {
        fprintf(stderr, "%s: waitpid failed\n", name);
        test_failures++;
    } else if (WIFSIGNALED(status)) {
        fprintf(stderr, "%s: child killed by signal %d (%s)\n", name, WTERMSIG(status),
                WTERMSIG(status) == SIGALRM ? "hang" : "crash");
        test_failures++;
    } else if (WEXITSTATUS(status) != 0) {
        fprintf(stderr, "%s: failed\n", name);
        test_failures++;
    }
}

/* The call returned `expected` and left a message containing `needle`. */
static void check_refused(const animrad_scene *scene, animrad_result result, animrad_result expected,
                          const char *needle)
{
    const char *message = animrad_scene_last_error(scene);
    if (result != expected || !strstr(message, needle)) {
        fprintf(stderr, "expected %s with a message naming '%s', got %s: '%s'\n", animrad_result_string(expected),
                needle, animrad_result_string(result), message);
        test_failures++;
    }
}

static animrad_scene *unit_quad_scene(uint32_t frames, float emission, test_mesh *quad)
{
    const double origin[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    memset(quad, 0, sizeof *quad);
    test_mesh_add_grid(quad, origin, u, v, 1, 0.5f, emission);
    animrad_scene *scene = test_scene_create(frames);
    animrad_mesh_desc desc = test_mesh_desc(quad, "quad");
    test_add_mesh(scene, &desc);
    return scene;
}

static void test_frame_count_limits(void)
{
    const uint32_t refused[] = {0, ANIMRAD_MAX_FRAMES + 1, UINT32_MAX};
    for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
        animrad_scene *scene = (animrad_scene *)&refused; /* must be overwritten with NULL */
        CHECK(animrad_scene_create(refused[i], &scene) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(scene == NULL);
    }
    animrad_scene *scene = NULL;
    CHECK_OK(animrad_scene_create(ANIMRAD_MAX_FRAMES, &scene));
    CHECK(animrad_scene_frame_count(scene) == ANIMRAD_MAX_FRAMES);
    animrad_scene_destroy(scene);
}

static void test_option_limits(void)
{
    test_mesh quad;
    animrad_scene *scene = unit_quad_scene(1, 1.0f, &quad);
    animrad_options options;
    animrad_options_init(&options);
    options.samples = 1025;
    check_refused(scene, animrad_solve(scene, &options), ANIMRAD_ERROR_INVALID_ARGUMENT, "1025 samples");
    options.samples = UINT32_MAX;
    check_refused(scene, animrad_solve(scene, &options), ANIMRAD_ERROR_INVALID_ARGUMENT, "samples");
    options.samples = 1;
    options.tolerance = NAN;
    check_refused(scene, animrad_solve(scene, &options), ANIMRAD_ERROR_INVALID_ARGUMENT, "tolerance");
    options.tolerance = 0;
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.shooter_sequence_length = UINT64_MAX; /* with a NULL sequence: refused before it is read */
    check_refused(scene, animrad_solve_experimental(scene, &options, &experimental), ANIMRAD_ERROR_INVALID_ARGUMENT,
                  "shooter_sequence");
    animrad_scene_destroy(scene);
    test_mesh_free(&quad);
}

/* A hand-written scene file: header, then one mesh record whose counts claim far more than the
 * file holds, its first array count matching the claim. */
static void write_claiming_file(const char *path, uint32_t frames, uint32_t vertex_count, uint32_t flags)
{
    uint8_t bytes[64];
    size_t n = 0;
    memcpy(bytes, "ANIMRAD", 8);
    n = 8;
    const uint32_t header[] = {1, frames, 1, 0};
    const uint32_t record[] = {0 /* name length */, vertex_count, 1, 3, 1, flags};
    for (size_t i = 0; i < 4; i++, n += 4)
        for (int b = 0; b < 4; b++)
            bytes[n + b] = (uint8_t)(header[i] >> (8 * b));
    for (size_t i = 0; i < 6; i++, n += 4)
        for (int b = 0; b < 4; b++)
            bytes[n + b] = (uint8_t)(record[i] >> (8 * b));
    uint64_t claimed = 3; /* triangle_vertices of the one triangle */
    for (int b = 0; b < 8; b++)
        bytes[n + b] = (uint8_t)(claimed >> (8 * b));
    n += 8;
    FILE *file = fopen(path, "wb");
    CHECK(file && fwrite(bytes, 1, n, file) == n);
    if (file)
        fclose(file);
}

static void read_expecting(const char *path, animrad_result expected, const char *needle)
{
    animrad_scene *scene = NULL;
    char message[512] = "";
    animrad_result result = animrad_scene_read_file(path, &scene, message, sizeof message);
    if (result != expected || scene != NULL || !strstr(message, needle)) {
        fprintf(stderr, "%s: expected %s naming '%s', got %s: '%s'\n", path, animrad_result_string(expected), needle,
                animrad_result_string(result), message);
        test_failures++;
    }
    animrad_scene_destroy(scene);
}

static char scratch_dir[] = "/tmp/animrad-test-limits-XXXXXX";

static void case_hostile_file_counts(void)
{
    struct rlimit limit = {READER_ADDRESS_SPACE, READER_ADDRESS_SPACE};
    CHECK(setrlimit(RLIMIT_AS, &limit) == 0);
    char path[128];
    snprintf(path, sizeof path, "%s/claims.animrad", scratch_dir);
    /* UINT32_MAX vertices in each of ANIMRAD_MAX_FRAMES frames: 1.3e15 floats claimed. */
    write_claiming_file(path, ANIMRAD_MAX_FRAMES, UINT32_MAX, 1);
    read_expecting(path, ANIMRAD_ERROR_FORMAT, "bytes remain");
    write_claiming_file(path, ANIMRAD_MAX_FRAMES + 1, 3, 0);
    read_expecting(path, ANIMRAD_ERROR_FORMAT, "frame count");
    write_claiming_file(path, 0, 3, 0);
    read_expecting(path, ANIMRAD_ERROR_FORMAT, "frame count");
    remove(path);
}

/* A named pipe is not a scene file: refused at once, not waited on (a hang freezes Blender). */
static void case_fifo_path(void)
{
    char path[128];
    snprintf(path, sizeof path, "%s/pipe.animrad", scratch_dir);
    CHECK(mkfifo(path, 0600) == 0);
    alarm(5);
    read_expecting(path, ANIMRAD_ERROR_IO, "not a regular file");
    remove(path);
}

/* The frame count limit is supported, not just accepted: a static scene of ANIMRAD_MAX_FRAMES
 * frames solves, and its last frame reads what its first does. */
static void case_max_frames_solve(void)
{
    const double origin[3] = {0, 0, 1}, u[3] = {0, 1, 0}, v[3] = {1, 0, 0};
    test_mesh floor_quad, lamp = {0};
    animrad_scene *scene = unit_quad_scene(ANIMRAD_MAX_FRAMES, 0.0f, &floor_quad);
    test_mesh_add_grid(&lamp, origin, u, v, 1, 0.0f, 1.0f); /* faces down onto the floor */
    animrad_mesh_desc desc = test_mesh_desc(&lamp, "lamp");
    test_add_mesh(scene, &desc);
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = 2;
    options.samples = 1;
    test_solve(scene, &options);
    float *first = test_corner_radiance(scene, 0, 0, NULL);
    float *last = test_corner_radiance(scene, 0, ANIMRAD_MAX_FRAMES - 1, NULL);
    CHECK(first[0] > 0);
    CHECK(memcmp(first, last, 3 * floor_quad.corner_count * sizeof *first) == 0);
    free(first);
    free(last);
    animrad_scene_destroy(scene);
    test_mesh_free(&floor_quad);
    test_mesh_free(&lamp);
}

static int count_shots(void *user_data, double fraction, uint64_t shots, double residual)
{
    (void)fraction;
    (void)residual;
    *(uint64_t *)user_data = shots;
    return shots >= 100000; /* far beyond what these scenes need: treated as a hang */
}

/* With no limit on shots, a solve stops when nothing is left to shoot. */
static void case_unlimited_shots_terminate(void)
{
    test_mesh quad;
    animrad_scene *scene = unit_quad_scene(2, 1.0f, &quad); /* a lone emitter: nothing receives */
    uint64_t shots = 0;
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = UINT64_MAX;
    options.tolerance = 1e-300;
    options.samples = 1;
    options.progress = count_shots;
    options.progress_user_data = &shots;
    test_solve(scene, &options);
    CHECK(shots == 1);
    animrad_scene_destroy(scene);
    test_mesh_free(&quad);

    /* A closed box: the unshot power only dies out through rounding to zero. */
    test_mesh box = {0};
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    test_mesh_add_box(&box, lo, hi, 1, 0.5f, 1.0f);
    scene = test_scene_create(1);
    animrad_mesh_desc desc = test_mesh_desc(&box, "box");
    test_add_mesh(scene, &desc);
    test_solve(scene, &options);
    CHECK(shots > 6 && shots < 100000);
    animrad_scene_destroy(scene);
    test_mesh_free(&box);
}

/* options.threads is any uint32_t: a huge value is refused, not passed to OpenMP. */
static void case_huge_thread_count(void)
{
    test_mesh quad;
    animrad_scene *scene = unit_quad_scene(1, 1.0f, &quad);
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = 1;
    options.threads = 100000;
    check_refused(scene, animrad_solve(scene, &options), ANIMRAD_ERROR_INVALID_ARGUMENT, "threads");
    options.threads = ANIMRAD_MAX_THREADS;
    options.samples = 1;
    CHECK_OK(animrad_solve(scene, &options));
    animrad_scene_destroy(scene);
    test_mesh_free(&quad);
}

/* Coordinates beyond ANIMRAD_MAX_COORDINATE would make rays longer than Embree can trace (about
 * 1.8e18, where Debian's Embree asserts and aborts): refused at the boundary, naming the object. */
static void case_far_point_light(void)
{
    test_mesh quad;
    animrad_scene *scene = unit_quad_scene(1, 1.0f, &quad);
    const float position[3] = {0.5f, 0.5f, 1e20f}, intensity[3] = {1, 1, 1};
    animrad_light_desc light;
    memset(&light, 0, sizeof light);
    light.name = "far light";
    light.type = ANIMRAD_LIGHT_POINT;
    light.position = position;
    light.intensity = intensity;
    check_refused(scene, animrad_scene_add_light(scene, &light, NULL), ANIMRAD_ERROR_INVALID_ARGUMENT, "far light");
    animrad_scene_destroy(scene);
    test_mesh_free(&quad);
}

static void case_far_geometry_refused(void)
{
    const double origin[3] = {0, 0, 1e19}, u[3] = {0, 1e19, 0}, v[3] = {1e19, 0, 0};
    test_mesh lamp = {0};
    test_mesh_add_grid(&lamp, origin, u, v, 1, 0.0f, 1.0f);
    animrad_scene *scene = test_scene_create(1);
    animrad_mesh_desc desc = test_mesh_desc(&lamp, "far lamp");
    check_refused(scene, animrad_scene_add_mesh(scene, &desc, NULL), ANIMRAD_ERROR_INVALID_ARGUMENT, "far lamp");
    animrad_scene_destroy(scene);
    test_mesh_free(&lamp);
}

/* The largest accepted scene: a lamp and a floor ANIMRAD_MAX_COORDINATE apart and as wide, lit by
 * face shots and a sun (whose rays run twice the scene's extent): solves, finite results. */
static void case_largest_coordinates_solve(void)
{
    const double big = ANIMRAD_MAX_COORDINATE;
    const double origin[3] = {-big / 2, -big / 2, big}, u[3] = {0, big, 0}, v[3] = {big, 0, 0};
    const double floor_origin[3] = {-big / 2, -big / 2, 0}, floor_u[3] = {big, 0, 0}, floor_v[3] = {0, big, 0};
    test_mesh lamp = {0}, floor_quad = {0};
    test_mesh_add_grid(&lamp, origin, u, v, 1, 0.0f, 1.0f);
    test_mesh_add_grid(&floor_quad, floor_origin, floor_u, floor_v, 2, 0.5f, 0.0f);
    animrad_scene *scene = test_scene_create(1);
    animrad_mesh_desc desc = test_mesh_desc(&lamp, "lamp");
    test_add_mesh(scene, &desc);
    desc = test_mesh_desc(&floor_quad, "floor");
    test_add_mesh(scene, &desc);
    const float direction[3] = {0, 0, -1}, intensity[3] = {1, 1, 1};
    animrad_light_desc light;
    memset(&light, 0, sizeof light);
    light.type = ANIMRAD_LIGHT_SUN;
    light.direction = direction;
    light.intensity = intensity;
    CHECK_OK(animrad_scene_add_light(scene, &light, NULL));
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = 2;
    options.samples = 4;
    options.threads = 1;
    CHECK_OK(animrad_solve(scene, &options));
    float *floor_radiance = test_corner_radiance(scene, 1, 0, NULL);
    for (uint32_t i = 0; floor_radiance && i < 3 * floor_quad.corner_count; i++)
        CHECK(isfinite(floor_radiance[i]) && floor_radiance[i] > 0);
    free(floor_radiance);
    animrad_scene_destroy(scene);
    test_mesh_free(&lamp);
    test_mesh_free(&floor_quad);
}

/* Zero corner normals are replaced by face normals; at large (finite) coordinates the stored
 * replacement must stay finite, or the scene no longer passes the API's own validation when written
 * to a file and read back. */
static void test_replaced_normals_stay_finite(void)
{
    /* Edges at the coordinate limit: the replacement is stored as a unit normal, not as the raw
     * cross product (1e30 here), and the scene survives a write and read. */
    const double origin[3] = {0, 0, 0}, u[3] = {1e15, 0, 0}, v[3] = {0, 1e15, 0};
    test_mesh quad = {0};
    test_mesh_add_grid(&quad, origin, u, v, 1, 0.5f, 1.0f);
    memset(quad.corner_normals, 0, 3 * quad.corner_count * sizeof *quad.corner_normals);
    animrad_scene *scene = test_scene_create(1);
    animrad_mesh_desc desc = test_mesh_desc(&quad, "big");
    test_add_mesh(scene, &desc);
    animrad_mesh_desc stored;
    CHECK_OK(animrad_scene_get_mesh(scene, 0, &stored));
    for (uint32_t i = 0; i < 3 * stored.corner_count; i++)
        CHECK(isfinite(stored.corner_normals[i]));
    char path[128];
    snprintf(path, sizeof path, "%s/normals.animrad", scratch_dir);
    CHECK_OK(animrad_scene_write_file(scene, path));
    animrad_scene *copy = NULL;
    char message[512] = "";
    animrad_result result = animrad_scene_read_file(path, &copy, message, sizeof message);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "written scene does not read back: %s\n", message);
        test_failures++;
    }
    animrad_scene_destroy(copy);
    animrad_scene_destroy(scene);
    remove(path);
    test_mesh_free(&quad);
}

/* Sizes past the solver's 32-bit indices or past 64 bits are LIMIT, found from counts alone (no
 * machine holds such a scene, so the estimate is what refuses it in animrad_solve). */
static void test_estimate_limits(void)
{
    animrad_mesh_counts halves[2];
    memset(halves, 0, sizeof halves);
    for (int i = 0; i < 2; i++) {
        halves[i].vertex_count = halves[i].triangle_count = halves[i].corner_count = 3;
        halves[i].face_count = 1u << 31;
    }
    uint64_t bytes = 0;
    /* 2^32 faces in all: LIMIT, not out of memory, and still an estimate. */
    CHECK(animrad_estimate_memory(1, halves, 2, 0, NULL, &bytes) == ANIMRAD_ERROR_LIMIT);
    CHECK(bytes > ((uint64_t)1 << 32) && bytes != UINT64_MAX);
    halves[1].face_count = (1u << 31) - 2; /* 2^32 - 2 faces: the most the solver indexes */
    CHECK_OK(animrad_estimate_memory(1, halves, 2, 0, NULL, &bytes));
    halves[0].corner_count = UINT32_MAX; /* corners count the same way */
    CHECK(animrad_estimate_memory(1, halves, 2, 0, NULL, &bytes) == ANIMRAD_ERROR_LIMIT);

    /* 200 meshes of UINT32_MAX of everything, per frame, over ANIMRAD_MAX_FRAMES frames and with
     * the most samples: more than 2^64 bytes, so the sum saturates instead of wrapping. */
    enum { HUGE_MESHES = 200 };
    animrad_mesh_counts *huge = calloc(HUGE_MESHES, sizeof *huge);
    for (int i = 0; huge && i < HUGE_MESHES; i++) {
        huge[i] = (animrad_mesh_counts){UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX, 0, 1, 1, 1, 1, 1};
    }
    animrad_options options;
    animrad_options_init(&options);
    options.samples = 1024;
    CHECK(huge && animrad_estimate_memory(ANIMRAD_MAX_FRAMES, huge, HUGE_MESHES, UINT32_MAX, &options, &bytes) ==
                      ANIMRAD_ERROR_LIMIT);
    CHECK(bytes == UINT64_MAX);
    free(huge);
}

/* The estimate grows with the frames: for a static mesh of quads, 56 bytes per corner and frame
 * (gathered radiance, form factor, gathered contribution) and 56 per face (unshot radiance, energy
 * taken, patch power), 70 a corner, plus per-frame scratch (the shooting patch's nodes and each
 * thread's rays: 15 KB here, 37 a corner) and the reduction chunks' rows (64 bytes a chunk: as many
 * as faces here, 16 a corner; 50,836 bytes a frame in all). */
static void test_estimate_grows_with_frames(void)
{
    test_mesh grid = {0};
    const double origin[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    test_mesh_add_grid(&grid, origin, u, v, 10, 0.5f, 1.0f);
    uint64_t bytes[2] = {0, 0};
    const uint32_t frames[2] = {10, 1010};
    for (int i = 0; i < 2; i++) {
        animrad_scene *scene = test_scene_create(frames[i]);
        animrad_mesh_desc desc = test_mesh_desc(&grid, "grid");
        test_add_mesh(scene, &desc);
        CHECK_OK(animrad_scene_estimate_memory(scene, NULL, &bytes[i]));
        animrad_scene_destroy(scene);
    }
    uint64_t per_frame = (bytes[1] - bytes[0]) / 1000;
    CHECK(per_frame >= 70u * grid.corner_count && per_frame <= 130u * grid.corner_count);
    test_mesh_free(&grid);
}

#if !defined(__SANITIZE_ADDRESS__)
/* AddressSanitizer maps its shadow memory as it goes: under a limited address space it aborts, so
 * this case runs in the plain build only.
 * A solve that needs more than the budget is refused with LIMIT before it allocates: the message
 * gives the estimate and names the mesh, and the scene is not frozen (meshes can still be added).
 * The address space is limited, so the budget is the same on every machine and an attempt to
 * allocate would fail. */
static void case_solve_over_budget_refused(void)
{
    struct rlimit limit = {2048u << 20, 2048u << 20};
    CHECK(setrlimit(RLIMIT_AS, &limit) == 0);
    CHECK(animrad_memory_budget() == (uint64_t)limit.rlim_cur);
    test_mesh grid = {0}, lamp;
    const double origin[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    test_mesh_add_grid(&grid, origin, u, v, 100, 0.5f, 1.0f); /* 40000 corners */
    animrad_scene *scene = test_scene_create(ANIMRAD_MAX_FRAMES);
    animrad_mesh_desc desc = test_mesh_desc(&grid, "big grid");
    test_add_mesh(scene, &desc);
    uint64_t bytes = 0;
    CHECK_OK(animrad_scene_estimate_memory(scene, NULL, &bytes));
    CHECK(bytes > 40000ull * ANIMRAD_MAX_FRAMES * 32); /* gathered radiance and contributions alone */
    check_refused(scene, animrad_solve(scene, NULL), ANIMRAD_ERROR_LIMIT, "mesh 'big grid'");
    char estimate[32];
    snprintf(estimate, sizeof estimate, "%llu bytes", (unsigned long long)bytes);
    CHECK(strstr(animrad_scene_last_error(scene), estimate) != NULL);
    animrad_scene_destroy(unit_quad_scene(1, 0.0f, &lamp));
    desc = test_mesh_desc(&lamp, "lamp");
    CHECK_OK(animrad_scene_add_mesh(scene, &desc, NULL));
    animrad_scene_destroy(scene);
    test_mesh_free(&grid);
    test_mesh_free(&lamp);
}
#endif

int main(void)
{
    if (!mkdtemp(scratch_dir)) {
        fprintf(stderr, "cannot create %s\n", scratch_dir);
        return 2;
    }
    test_frame_count_limits();
    test_option_limits();
    test_replaced_normals_stay_finite();
    test_estimate_limits();
    test_estimate_grows_with_frames();
    run_isolated("hostile scene file counts", case_hostile_file_counts);
    run_isolated("scene file path is a named pipe", case_fifo_path);
    run_isolated("solve at ANIMRAD_MAX_FRAMES", case_max_frames_solve);
    run_isolated("unlimited shots terminate", case_unlimited_shots_terminate);
    run_isolated("options.threads = 100000", case_huge_thread_count);
    run_isolated("point light at 1e20", case_far_point_light);
    run_isolated("geometry at 1e19", case_far_geometry_refused);
    run_isolated("largest coordinates", case_largest_coordinates_solve);
#if !defined(__SANITIZE_ADDRESS__)
    run_isolated("solve over the memory budget", case_solve_over_budget_refused);
#endif
    rmdir(scratch_dir);
    return test_finish("test_limits");
}
