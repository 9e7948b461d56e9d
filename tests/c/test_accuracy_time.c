/* Accuracy case 8, time. The radiosity system is block diagonal over frames, so a frame of an
 * animation must read what a one-frame solve of that frame's scene reads when it shoots the same
 * faces in the same order (test_shooter_sequence / test_solve_replay): whatever another frame holds
 * must leave no trace.
 *   - an emitter switching off at frame K: frames from K on equal the scene with that emitter dark
 *     (its geometry kept), frames before equal it lit;
 *   - an emitting object appearing at frame K (presence): frames before equal the scene without it,
 *     replaying the sequence without its shots; frames from K on equal the scene with it;
 *   - a box moving through the zero-thickness wall between a lit and a closed dark room: no NaN, and
 *     when the wall plane falls on the box's grid lines (no face straddles it) the dark room and the
 *     box's faces on its side read exactly 0 in every frame; when faces straddle it, the dark room
 *     reads exactly 0 in the frames where the box is wholly on one side, and while it crosses, the
 *     light that its straddling faces (one radiosity each, lit on one side) carry over stays below
 *     1 % of the lit room's mean;
 *   - a TV whose color changes every frame: each frame equals the one-frame solve of its color;
 *   - a static scene of 1, 65 and 1000 frames: every frame bitwise equal to the one-frame solve,
 *     and the library's memory estimate at least the peak resident memory each solve added to the
 *     process (not under AddressSanitizer, whose shadow memory the estimate does not count). */
#include <math.h>
#include <string.h>

#include "test_util.h"

enum { FRAMES = 6, SWITCH_FRAME = 3, ROOM_FACES = 3 };

/* Replays are bitwise in principle (same shooters, same static form factors); the bar allows the
 * rounding of a float output and of summation in another order. */
#define REPLAY_RELATIVE 1e-5
#define REPLAY_ABSOLUTE 1e-7

static animrad_options converge_options(void)
{
    animrad_options options = test_replay_options();
    options.tolerance = 1e-4;
    return options;
}

/* The room of the switch, appearance and TV cases: an inward box [0,3]^3, reflectance 0.6. */
static void build_room(test_mesh *room)
{
    const double lo[3] = {0, 0, 0}, hi[3] = {3, 3, 3};
    test_mesh_add_box(room, lo, hi, ROOM_FACES, 0.6f, 0.0f);
}

/* A downward-facing square lamp of side 0.5 under the ceiling at (x, y). */
static void build_lamp(test_mesh *lamp, double x, double y, float emission)
{
    const double origin[3] = {x, y, 2.9}, edge_u[3] = {0, 0.5, 0}, edge_v[3] = {0.5, 0, 0};
    test_mesh_add_grid(lamp, origin, edge_u, edge_v, 1, 0.0f, emission);
}

/* Adds mesh with its emission given per frame (frames * face_count RGB triples). */
static uint32_t add_with_emission(animrad_scene *scene, const test_mesh *mesh, const char *name,
                                  const float *emission_per_frame)
{
    animrad_mesh_desc desc = test_mesh_desc(mesh, name);
    desc.emission = emission_per_frame;
    desc.emission_per_frame = 1;
    return test_add_mesh(scene, &desc);
}

/* Every face of mesh emits rgb in frame f (frames * face_count triples, malloc'd). */
static float *emission_frames(const test_mesh *mesh, uint32_t frames, const float (*rgb)[3])
{
    float *emission = test_frames_repeated(mesh->emission, 3 * (size_t)mesh->face_count, frames);
    for (uint32_t f = 0; f < frames; f++)
        for (uint32_t face = 0; face < mesh->face_count; face++)
            memcpy(emission + 3 * ((size_t)f * mesh->face_count + face), rgb[f], sizeof rgb[f]);
    return emission;
}

static void emitter_switching_off(void)
{
    test_mesh room = {0}, steady = {0}, switched = {0};
    build_room(&room);
    build_lamp(&steady, 0.5, 0.5, 1.0f);
    build_lamp(&switched, 2.0, 2.0, 4.0f);
    float rgb[FRAMES][3];
    for (uint32_t f = 0; f < FRAMES; f++)
        for (int c = 0; c < 3; c++)
            rgb[f][c] = f < SWITCH_FRAME ? 4.0f : 0.0f;
    float *emission = emission_frames(&switched, FRAMES, (const float (*)[3])rgb);

    animrad_scene *animation = test_scene_create(FRAMES);
    test_add_test_mesh(animation, &room, "room");
    test_add_test_mesh(animation, &steady, "steady lamp");
    add_with_emission(animation, &switched, "switched lamp", emission);
    animrad_options options = converge_options();
    test_solve_whole_faces(animation, &options);
    size_t length = 0;
    uint64_t *sequence = test_shooter_sequence(animation, UINT32_MAX, &length);

    animrad_scene *lit = test_scene_create(1), *dark = test_scene_create(1);
    for (int s = 0; s < 2; s++) {
        animrad_scene *single = s ? dark : lit;
        test_add_test_mesh(single, &room, "room");
        test_add_test_mesh(single, &steady, "steady lamp");
        add_with_emission(single, &switched, "switched lamp", rgb[s ? SWITCH_FRAME : 0]);
        test_solve_replay(single, sequence, length);
    }
    for (uint32_t f = 0; f < FRAMES; f++)
        test_check_frames_match(animation, f, f < SWITCH_FRAME ? lit : dark, 0, REPLAY_RELATIVE, REPLAY_ABSOLUTE);
    /* No trace in time either: the frames after the switch do not differ from one another. */
    for (uint32_t f = SWITCH_FRAME + 1; f < FRAMES; f++)
        test_check_frames_match(animation, SWITCH_FRAME, animation, f, 0, 0);
    printf("emitter switching off at frame %d of %d: %zu shots replayed against the lit and the dark scene\n",
           SWITCH_FRAME, FRAMES, length);

    free(sequence);
    free(emission);
    animrad_scene_destroy(animation);
    animrad_scene_destroy(lit);
    animrad_scene_destroy(dark);
    test_mesh_free(&room);
    test_mesh_free(&steady);
    test_mesh_free(&switched);
}

static void object_appearing(void)
{
    const double lo[3] = {1.8, 0.6, 0.0}, hi[3] = {2.4, 1.2, 0.6};
    test_mesh room = {0}, lamp = {0}, object = {0};
    build_room(&room);
    build_lamp(&lamp, 1.25, 1.25, 1.0f);
    test_mesh_add_solid_box(&object, lo, hi, 2, 0.5f, 2.0f);
    uint8_t presence[FRAMES];
    for (uint32_t f = 0; f < FRAMES; f++)
        presence[f] = f >= SWITCH_FRAME;

    animrad_scene *animation = test_scene_create(FRAMES);
    test_add_test_mesh(animation, &room, "room");
    test_add_test_mesh(animation, &lamp, "lamp");
    animrad_mesh_desc desc = test_mesh_desc(&object, "object");
    desc.presence = presence;
    uint32_t object_index = test_add_mesh(animation, &desc);
    animrad_options options = converge_options();
    test_solve_whole_faces(animation, &options);
    size_t length = 0, length_without = 0;
    uint64_t *sequence = test_shooter_sequence(animation, UINT32_MAX, &length);
    uint64_t *sequence_without = test_shooter_sequence(animation, object_index, &length_without);
    CHECK(length_without < length); /* the object did shoot */

    animrad_scene *with = test_scene_create(1), *without = test_scene_create(1);
    test_add_test_mesh(with, &room, "room");
    test_add_test_mesh(with, &lamp, "lamp");
    test_add_test_mesh(with, &object, "object");
    test_solve_replay(with, sequence, length);
    test_add_test_mesh(without, &room, "room");
    test_add_test_mesh(without, &lamp, "lamp");
    test_solve_replay(without, sequence_without, length_without);

    for (uint32_t f = 0; f < FRAMES; f++) {
        if (f >= SWITCH_FRAME) {
            test_check_frames_match(animation, f, with, 0, REPLAY_RELATIVE, REPLAY_ABSOLUTE);
            continue;
        }
        for (uint32_t mesh = 0; mesh < object_index; mesh++) {
            size_t count = 0, differing = 0;
            float *got = test_corner_radiance(animation, mesh, f, &count);
            float *expected = test_corner_radiance(without, mesh, 0, NULL);
            for (size_t k = 0; k < count; k++)
                differing += !(fabs(got[k] - expected[k]) <= REPLAY_RELATIVE * fabs(expected[k]) + REPLAY_ABSOLUTE);
            if (differing)
                fprintf(stderr, "object appearing: frame %u mesh %u differs from the scene without it in %zu of %zu values\n",
                        f, mesh, differing, count);
            CHECK(differing == 0);
            free(got);
            free(expected);
        }
        size_t count = 0, nonzero = 0;
        float *absent = test_corner_radiance(animation, object_index, f, &count);
        for (size_t k = 0; k < count; k++)
            nonzero += absent[k] != 0.0f;
        CHECK(nonzero == 0);
        free(absent);
    }
    printf("object appearing at frame %d of %d: %zu shots (%zu of the object) replayed with and without it\n",
           SWITCH_FRAME, FRAMES, length, length - length_without);

    free(sequence);
    free(sequence_without);
    animrad_scene_destroy(animation);
    animrad_scene_destroy(with);
    animrad_scene_destroy(without);
    test_mesh_free(&room);
    test_mesh_free(&lamp);
    test_mesh_free(&object);
}

enum { WALL_FRAMES = 5, BOX_FACES = 4 };
#define WALL_X 2.0
#define BOX_SIZE 0.5

/* Whether face `face` of the box lies wholly beyond the wall (x >= WALL_X) in frame f. */
static int face_beyond_wall(const test_mesh *box, const float *positions, uint32_t face)
{
    for (uint32_t t = 2 * face; t < 2 * face + 2; t++) /* test_mesh quads: two triangles a face */
        for (int k = 0; k < 3; k++)
            if (positions[3 * (size_t)box->triangle_vertices[3 * t + k]] < WALL_X)
                return 0;
    return 1;
}

/* Two rooms [0,2] and [2,4] along x sharing the wall x = 2; a lamp lights room A. A box of
 * BOX_FACES x BOX_FACES faces a side moves along x through the wall: its near side at box_x[f]. */
static void box_through_wall(const double box_x[WALL_FRAMES], int aligned)
{
    const double a_lo[3] = {0, 0, 0}, a_hi[3] = {2, 2, 2}, b_lo[3] = {2, 0, 0}, b_hi[3] = {4, 2, 2};
    const double box_lo[3] = {0, 0.75, 0.5}, box_hi[3] = {BOX_SIZE, 1.25, 1.0};
    test_mesh room_a = {0}, room_b = {0}, lamp = {0}, box = {0};
    test_mesh_add_box(&room_a, a_lo, a_hi, 4, 0.6f, 0.0f);
    test_mesh_add_box(&room_b, b_lo, b_hi, 4, 0.6f, 0.0f);
    {
        const double origin[3] = {0.75, 0.75, 1.9}, edge_u[3] = {0, 0.5, 0}, edge_v[3] = {0.5, 0, 0};
        test_mesh_add_grid(&lamp, origin, edge_u, edge_v, 1, 0.0f, 10.0f);
    }
    test_mesh_add_solid_box(&box, box_lo, box_hi, BOX_FACES, 0.8f, 0.0f);
    double offsets[WALL_FRAMES][3];
    for (uint32_t f = 0; f < WALL_FRAMES; f++) {
        offsets[f][0] = box_x[f];
        offsets[f][1] = offsets[f][2] = 0;
    }
    float *positions = test_frames_translated(box.positions, box.vertex_count, WALL_FRAMES,
                                              (const double (*)[3])offsets);
    float *normals = test_frames_repeated(box.corner_normals, 3 * (size_t)box.corner_count, WALL_FRAMES);

    animrad_scene *scene = test_scene_create(WALL_FRAMES);
    uint32_t a_index = test_add_test_mesh(scene, &room_a, "room A");
    uint32_t b_index = test_add_test_mesh(scene, &room_b, "room B");
    test_add_test_mesh(scene, &lamp, "lamp");
    animrad_mesh_desc desc = test_mesh_desc(&box, "box");
    desc.positions = positions;
    desc.corner_normals = normals;
    desc.positions_per_frame = 1;
    uint32_t box_index = test_add_mesh(scene, &desc);
    animrad_options options = converge_options();
    test_solve(scene, &options);

    size_t nonfinite = test_nonfinite_values(scene);
    CHECK(nonfinite == 0);
    for (uint32_t f = 0; f < WALL_FRAMES; f++) {
        const float *frame_positions = positions + 3 * (size_t)box.vertex_count * f;
        int straddles = box_x[f] < WALL_X && box_x[f] + BOX_SIZE > WALL_X;
        size_t count = 0, lit_b = 0, lit_box_beyond = 0;
        double brightest_b = 0, sum_a = 0, sum_b = 0;
        float *rgb_a = test_corner_radiance(scene, a_index, f, &count);
        for (size_t k = 0; k < count; k++)
            sum_a += rgb_a[k];
        float *rgb_b = test_corner_radiance(scene, b_index, f, &count);
        for (size_t k = 0; k < count; k++) {
            lit_b += rgb_b[k] != 0.0f;
            brightest_b = fmax(brightest_b, rgb_b[k]);
            sum_b += rgb_b[k];
        }
        float *rgb_box = test_corner_radiance(scene, box_index, f, NULL);
        uint32_t faces_beyond = 0;
        for (uint32_t face = 0; face < box.face_count; face++) {
            if (!face_beyond_wall(&box, frame_positions, face))
                continue;
            faces_beyond++;
            for (size_t k = 12 * (size_t)face; k < 12 * (size_t)face + 12; k++) /* 4 corners x RGB */
                lit_box_beyond += rgb_box[k] != 0.0f;
        }
        printf("box through the wall (%s), frame %u, near side x = %.3f: room B %zu of %zu values lit "
               "(brightest %.3g, mean %.3g of room A's), box faces beyond the wall %u, %zu of their values lit\n",
               aligned ? "wall on a grid line" : "faces straddle the wall", f, box_x[f], lit_b, count, brightest_b,
               sum_a > 0 ? sum_b / sum_a : 0.0, faces_beyond, lit_box_beyond);
        if (aligned || !straddles) {
            CHECK(lit_b == 0);
            CHECK(lit_box_beyond == 0);
        } else {
            CHECK(sum_b <= 0.01 * sum_a);
        }
        free(rgb_a);
        free(rgb_b);
        free(rgb_box);
    }

    free(positions);
    free(normals);
    animrad_scene_destroy(scene);
    test_mesh_free(&room_a);
    test_mesh_free(&room_b);
    test_mesh_free(&lamp);
    test_mesh_free(&box);
}

enum { TV_FRAMES = 8 };

static void tv_colors(void)
{
    const double screen_origin[3] = {2.95, 1.0, 0.8}, screen_u[3] = {0, 1.0, 0}, screen_v[3] = {0, 0, 0.6};
    const double crate_lo[3] = {0.5, 0.5, 0}, crate_hi[3] = {1.3, 1.3, 0.8};
    test_mesh room = {0}, screen = {0}, crate = {0};
    build_room(&room);
    test_mesh_add_grid(&screen, screen_origin, screen_v, screen_u, 2, 0.02f, 0.0f); /* faces -x */
    test_mesh_add_solid_box(&crate, crate_lo, crate_hi, 2, 0.5f, 0.0f);
    float rgb[TV_FRAMES][3];
    for (uint32_t f = 0; f < TV_FRAMES; f++) {
        rgb[f][0] = (float)(0.5 + 4.5 * ((f * 5) % 8) / 7.0);
        rgb[f][1] = (float)(0.2 + 3.0 * ((f * 3) % 8) / 7.0);
        rgb[f][2] = f % 3 == 1 ? 0.0f : (float)(1.0 + f);
    }
    float *emission = emission_frames(&screen, TV_FRAMES, (const float (*)[3])rgb);

    animrad_scene *animation = test_scene_create(TV_FRAMES);
    test_add_test_mesh(animation, &room, "room");
    add_with_emission(animation, &screen, "screen", emission);
    test_add_test_mesh(animation, &crate, "crate");
    animrad_options options = converge_options();
    test_solve_whole_faces(animation, &options);
    size_t length = 0;
    uint64_t *sequence = test_shooter_sequence(animation, UINT32_MAX, &length);
    for (uint32_t f = 0; f < TV_FRAMES; f++) {
        animrad_scene *single = test_scene_create(1);
        test_add_test_mesh(single, &room, "room");
        add_with_emission(single, &screen, "screen", emission + 3 * (size_t)screen.face_count * f);
        test_add_test_mesh(single, &crate, "crate");
        test_solve_replay(single, sequence, length);
        test_check_frames_match(animation, f, single, 0, REPLAY_RELATIVE, REPLAY_ABSOLUTE);
        animrad_scene_destroy(single);
    }
    printf("TV changing color every frame: %d frames, each equal to its one-frame replay of %zu shots\n", TV_FRAMES,
           length);

    free(sequence);
    free(emission);
    animrad_scene_destroy(animation);
    test_mesh_free(&room);
    test_mesh_free(&screen);
    test_mesh_free(&crate);
}

/* Solves the static room scene of test_room_scene over `frames` frames; checks the memory estimate
 * against the peak the scene and its solve added to the process. */
static animrad_scene *solve_static(uint32_t frames, uint64_t *out_shots)
{
    test_reset_peak_memory();
    long before = test_memory_status_kib("VmHWM"), file_before = test_memory_status_kib("RssFile");
    animrad_scene *scene = test_room_scene(4, frames, TEST_OBJECT_STATIC, 0);
    animrad_options options = converge_options();
    options.tolerance = 1e-3;
    test_solve(scene, &options);
    long peak = test_memory_status_kib("VmHWM"), file_after = test_memory_status_kib("RssFile");
    uint64_t estimate = 0;
    CHECK_OK(animrad_scene_estimate_memory(scene, &options, &estimate));
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.frames == frames);
    CHECK(stats.dynamic_rays == 0);
    *out_shots = stats.shots;
    printf("static scene, %u frames: %llu shots, %u receivers; peak resident memory %ld KiB, %ld KiB above the "
           "process before the scene was built (%ld KiB of it mapped from files); the library's estimate %llu KiB\n",
           frames, (unsigned long long)stats.shots, stats.receivers, peak, peak - before, file_after - file_before,
           (unsigned long long)(estimate / 1024));
#if !defined(__SANITIZE_ADDRESS__)
    /* The code the first solve runs (Embree's kernels above all) is mapped from files on first use,
     * as much of it as the page cache's read-ahead brings: not memory the library allocates. */
    long allocated = peak - before - (file_after - file_before);
    CHECK(before > 0 && file_before >= 0 && allocated > 0 && (uint64_t)allocated * 1024 <= estimate);
#endif
    return scene;
}

static void static_frames(void)
{
    uint64_t single_shots = 0;
    animrad_scene *single = solve_static(1, &single_shots);
    const uint32_t counts[2] = {65, 1000};
    for (int c = 0; c < 2; c++) {
        uint64_t shots = 0;
        animrad_scene *animation = solve_static(counts[c], &shots);
        CHECK(shots == single_shots);
        size_t length = 0, single_length = 0;
        uint64_t *sequence = test_shooter_sequence(animation, UINT32_MAX, &length);
        uint64_t *single_sequence = test_shooter_sequence(single, UINT32_MAX, &single_length);
        CHECK(length == single_length && memcmp(sequence, single_sequence, length * sizeof *sequence) == 0);
        free(sequence);
        free(single_sequence);
        for (uint32_t f = 0; f < counts[c]; f++)
            test_check_frames_match(animation, f, single, 0, 0, 0);
        animrad_scene_destroy(animation);
    }
    animrad_scene_destroy(single);
}

int main(void)
{
    /* Near side of the box: wholly in room A, then the wall on its grid lines 3, 2 and 1, then
     * wholly in room B. The straddling variant puts the wall inside faces. */
    const double aligned[WALL_FRAMES] = {1.25, 1.625, 1.75, 1.875, 2.25};
    const double straddling[WALL_FRAMES] = {1.3, 1.7, 1.8, 1.9, 2.3};
    static_frames(); /* first, while the process's memory is fresh: the peaks then show each solve */
    emitter_switching_off();
    object_appearing();
    tv_colors();
    box_through_wall(aligned, 1);
    box_through_wall(straddling, 0);
    return test_finish("test_accuracy_time");
}
