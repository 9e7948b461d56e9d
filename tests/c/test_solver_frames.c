/* A scene that does not change over its m frames must give m identical frames, equal to the
 * one-frame solve of the same scene: bitwise when every mesh is static (one computation serves all
 * frames), to float rounding when the unchanging object is given per frame (the per-frame path). */
#include <string.h>

#include "test_util.h"

enum { WALL_FACES = 4, SHOTS = 150 };

static void check_unchanging(uint32_t frames, test_object_motion motion, animrad_scene *single)
{
    animrad_scene *animation = test_room_scene(WALL_FACES, frames, motion, 0);
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = SHOTS;
    test_solve_whole_faces(animation, &options);

    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(animation, &stats));
    CHECK(stats.frames == frames);
    CHECK(stats.shots == SHOTS);
    if (motion == TEST_OBJECT_STATIC)
        CHECK(stats.dynamic_rays == 0);

    for (uint32_t f = 1; f < frames; f++)
        test_check_frames_match(animation, 0, animation, f, motion == TEST_OBJECT_STATIC ? 0.0 : 1e-5, 1e-7);
    test_check_frames_match(animation, 0, single, 0, 1e-5, 1e-7);
    test_check_frames_match(animation, frames - 1, single, 0, 1e-5, 1e-7);
    animrad_scene_destroy(animation);
}

int main(void)
{
    animrad_scene *single = test_room_scene(WALL_FACES, 1, TEST_OBJECT_STATIC, 0);
    animrad_options options;
    animrad_options_init(&options);
    options.max_shots = SHOTS;
    test_solve_whole_faces(single, &options);

    check_unchanging(5, TEST_OBJECT_STATIC, single);
    check_unchanging(65, TEST_OBJECT_STATIC, single);
    check_unchanging(5, TEST_OBJECT_STILL, single);

    animrad_scene_destroy(single);
    return test_finish("test_solver_frames");
}
