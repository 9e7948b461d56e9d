/* Results do not depend on the thread count: a room with a static crate and a moving object over
 * 3 frames solved with 1 and 2 threads gives bitwise identical corner radiance in every mesh and
 * frame and the same shot history, in simultaneous and per-frame mode, whether the scene is solved
 * again or built afresh. */
#include <string.h>

#include "test_util.h"

enum { WALL_FACES = 6, FRAMES = 3, SHOTS = 60 };

static void solve_with_threads(animrad_scene *scene, animrad_mode mode, uint32_t threads)
{
    animrad_options options;
    memset(&options, 0, sizeof options);
    options.mode = mode;
    options.max_shots = SHOTS;
    options.threads = threads;
    test_solve(scene, &options);
    animrad_stats stats;
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.threads == threads);
    CHECK(stats.rays > 0);
}

/* The history (malloc'd) and its length. */
static animrad_shot_record *history(const animrad_scene *scene, size_t *out_count)
{
    size_t count = 0;
    CHECK_OK(animrad_get_history(scene, NULL, 0, &count));
    animrad_shot_record *records = calloc(count ? count : 1, sizeof *records);
    CHECK_OK(animrad_get_history(scene, records, count, out_count));
    CHECK(*out_count == count);
    return records;
}

static void check_same_history(const animrad_scene *a, const animrad_scene *b)
{
    size_t count_a = 0, count_b = 0;
    animrad_shot_record *records_a = history(a, &count_a), *records_b = history(b, &count_b);
    CHECK(count_a == count_b);
    CHECK(count_a >= SHOTS);
    size_t differences = 0;
    for (size_t k = 0; k < count_a && k < count_b; k++) {
        int same = records_a[k].shooter == records_b[k].shooter && records_a[k].frame == records_b[k].frame &&
                   memcmp(&records_a[k].residual, &records_b[k].residual, sizeof(double)) == 0 &&
                   memcmp(&records_a[k].relative, &records_b[k].relative, sizeof(double)) == 0;
        if (!same && differences++ == 0)
            fprintf(stderr, "shot %zu differs: shooter %llx frame %u residual %.17g vs shooter %llx frame %u "
                    "residual %.17g\n", k, (unsigned long long)records_a[k].shooter, records_a[k].frame,
                    records_a[k].residual, (unsigned long long)records_b[k].shooter, records_b[k].frame,
                    records_b[k].residual);
    }
    CHECK(differences == 0);
    free(records_a);
    free(records_b);
}

static void check_same_results(const animrad_scene *a, const animrad_scene *b)
{
    for (uint32_t f = 0; f < FRAMES; f++)
        test_check_frames_match(a, f, b, f, 0.0, 0.0);
    check_same_history(a, b);
}

static void compare_thread_counts(animrad_mode mode)
{
    animrad_scene *one = test_room_scene(WALL_FACES, FRAMES, TEST_OBJECT_MOVING, 0);
    animrad_scene *two = test_room_scene(WALL_FACES, FRAMES, TEST_OBJECT_MOVING, 0);
    solve_with_threads(one, mode, 1);
    solve_with_threads(two, mode, 2);
    check_same_results(one, two);

    /* Solving again starts from scratch: the same scene with the other thread count agrees too. */
    solve_with_threads(two, mode, 1);
    check_same_results(one, two);
    solve_with_threads(one, mode, 2);
    check_same_results(one, two);
    animrad_scene_destroy(one);
    animrad_scene_destroy(two);
}

int main(void)
{
    compare_thread_counts(ANIMRAD_MODE_SIMULTANEOUS);
    compare_thread_counts(ANIMRAD_MODE_PER_FRAME);
    return test_finish("test_solver_threads");
}
