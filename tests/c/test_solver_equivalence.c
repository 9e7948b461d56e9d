/* Equivalence: the radiosity system is block diagonal over frames, so frame f of a simultaneous
 * solve must equal a one-frame solve of frame f's geometry that shoots the same faces in the same
 * order (up to float rounding). The moving object is a dynamic mesh in the animation and a static
 * one in the one-frame scenes, so this compares the mask path (one ray set, bits per frame) and the
 * per-frame path against plain single-frame tracing. The same holds for each frame of a per-frame
 * solve and its own shooter order. */
#include <string.h>

#include "test_util.h"

enum { FRAMES = 4, SHOTS = 40, WALL_FACES = 4, OBJECT_MESH = 2 };

/* Copies up to `capacity` history records' shooters and frames; returns the number of shots. */
static size_t read_history(animrad_scene *scene, uint64_t *shooters, uint32_t *frames, size_t capacity)
{
    size_t count = 0;
    animrad_shot_record *records = calloc(capacity, sizeof *records);
    CHECK_OK(animrad_get_history(scene, records, capacity, &count));
    for (size_t k = 0; k < count && k < capacity; k++) {
        shooters[k] = records[k].shooter;
        frames[k] = records[k].frame;
    }
    free(records);
    return count;
}

/* Solves a one-frame scene of motion frame `frame` replaying `sequence`, and compares it with frame
 * `frame` of the animation. */
static void check_replay(animrad_scene *animation, uint32_t frame, const uint64_t *sequence, size_t length)
{
    animrad_scene *single = test_room_scene(WALL_FACES, 1, TEST_OBJECT_STATIC, frame);
    animrad_options options = test_replay_options();
    test_solve_sequence(single, &options, sequence, length);

    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(single, &stats));
    CHECK(stats.shots == length);
    size_t count = 0;
    CHECK_OK(animrad_get_history(single, NULL, 0, &count));
    CHECK(count == length);

    test_check_frames_match(animation, frame, single, 0, 1e-5, 1e-7);
    animrad_scene_destroy(single);
}

static void simultaneous(void)
{
    animrad_scene *animation = test_room_scene(WALL_FACES, FRAMES, TEST_OBJECT_MOVING, 0);
    animrad_options options = test_replay_options();
    options.threads = 0;
    options.max_shots = SHOTS;
    test_solve_whole_faces(animation, &options);

    uint64_t sequence[SHOTS];
    uint32_t frames[SHOTS];
    size_t count = read_history(animation, sequence, frames, SHOTS);
    CHECK(count == SHOTS);
    size_t object_shots = 0;
    for (size_t k = 0; k < count && k < SHOTS; k++) {
        CHECK(frames[k] == UINT32_MAX);
        object_shots += sequence[k] >> 32 == OBJECT_MESH;
    }
    /* Both paths must be exercised: static shooters (masks) and the moving object (per frame). */
    CHECK(object_shots > 0 && object_shots < SHOTS);

    for (uint32_t f = 0; f < FRAMES; f++)
        check_replay(animation, f, sequence, count < SHOTS ? count : SHOTS);
    animrad_scene_destroy(animation);
}

static void per_frame(void)
{
    animrad_scene *animation = test_room_scene(WALL_FACES, FRAMES, TEST_OBJECT_MOVING, 0);
    animrad_options options = test_replay_options();
    options.threads = 0;
    options.mode = ANIMRAD_MODE_PER_FRAME;
    options.max_shots = SHOTS;
    test_solve_whole_faces(animation, &options);

    uint64_t sequence[FRAMES * SHOTS];
    uint32_t frames[FRAMES * SHOTS];
    size_t count = read_history(animation, sequence, frames, FRAMES * SHOTS);
    CHECK(count == FRAMES * SHOTS);
    for (uint32_t f = 0; f < FRAMES; f++) {
        uint64_t frame_sequence[FRAMES * SHOTS];
        size_t length = 0;
        for (size_t k = 0; k < count && k < FRAMES * SHOTS; k++)
            if (frames[k] == f)
                frame_sequence[length++] = sequence[k];
        CHECK(length == SHOTS);
        check_replay(animation, f, frame_sequence, length);
    }
    animrad_scene_destroy(animation);
}

int main(void)
{
    simultaneous();
    per_frame();
    return test_finish("test_solver_equivalence");
}
