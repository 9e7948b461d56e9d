/* A distant set (ANIMRAD_LIGHT_DISTANT_SET, a world split into directions) is its directions as
 * suns shot at once: a floor with a box on it, lit by five directions whose intensities change
 * per frame (one is dark in frame 1), gathers what it gathers from the same five suns, to float
 * rounding (the set sums its directions in one shot, the suns in five), in one light shot; and
 * reads bitwise the same for one and two threads. The surfaces reflect nothing: what a face
 * takes differs where a shadow's edge crosses it (a sun integrates it over the face,
 * docs/ALGORITHM.md §9; a set's directions take their corners'). */
#include <string.h>

#include "test_util.h"

#define FRAMES 2
#define DIRECTIONS 5

static const float directions[3 * DIRECTIONS] = {0, 0, -1, 0.6f, 0.2f, -1, -0.5f, 0.4f, -0.8f,
                                                  0.1f, -0.9f, -0.4f, 0.7f, 0.7f, -0.2f};

static float intensity(uint32_t frame, uint32_t direction, int channel)
{
    if (frame == 1 && direction == 2)
        return 0;
    return 0.4f + 0.1f * (float)direction + 0.05f * (float)channel + 0.3f * (float)frame;
}

/* The floor and the box (meshes 0 and 1), and the light as one set or as DIRECTIONS suns. */
static animrad_scene *build(test_mesh *floor, test_mesh *box, int as_set)
{
    const double origin[3] = {-2, -2, 0}, u[3] = {4, 0, 0}, v[3] = {0, 4, 0};
    const double lo[3] = {-0.5, -0.5, 0}, hi[3] = {0.5, 0.5, 1};
    memset(floor, 0, sizeof *floor);
    memset(box, 0, sizeof *box);
    test_mesh_add_grid(floor, origin, u, v, 8, 0.0f, 0.0f);
    test_mesh_add_solid_box(box, lo, hi, 2, 0.0f, 0.0f);
    animrad_scene *scene = test_scene_create(FRAMES);
    test_add_test_mesh(scene, floor, "floor");
    test_add_test_mesh(scene, box, "box");
    if (as_set) {
        float values[FRAMES * DIRECTIONS * 3];
        for (uint32_t f = 0; f < FRAMES; f++)
            for (uint32_t k = 0; k < DIRECTIONS; k++)
                for (int c = 0; c < 3; c++)
                    values[(f * DIRECTIONS + k) * 3 + c] = intensity(f, k, c);
        animrad_light_desc set = {.name = "sky", .type = ANIMRAD_LIGHT_DISTANT_SET, .direction = directions,
                                  .intensity = values, .intensity_per_frame = 1, .direction_count = DIRECTIONS};
        CHECK_OK(animrad_scene_add_light(scene, &set, NULL));
        return scene;
    }
    for (uint32_t k = 0; k < DIRECTIONS; k++) {
        float values[FRAMES * 3];
        for (uint32_t f = 0; f < FRAMES; f++)
            for (int c = 0; c < 3; c++)
                values[f * 3 + c] = intensity(f, k, c);
        animrad_light_desc sun = {.type = ANIMRAD_LIGHT_SUN, .direction = directions + 3 * k, .intensity = values,
                                  .intensity_per_frame = 1};
        CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    }
    return scene;
}

static animrad_stats solve(animrad_scene *scene, uint32_t threads)
{
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-6;
    options.threads = threads;
    test_solve(scene, &options);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    return stats;
}

int main(void)
{
    test_mesh meshes[6];
    animrad_scene *suns = build(&meshes[0], &meshes[1], 0);
    animrad_scene *set = build(&meshes[2], &meshes[3], 1);
    animrad_scene *set_two_threads = build(&meshes[4], &meshes[5], 1);
    animrad_stats sun_stats = solve(suns, 1), set_stats = solve(set, 1);
    solve(set_two_threads, 2);
    CHECK(sun_stats.light_shots == DIRECTIONS && set_stats.light_shots == 1);
    for (uint32_t f = 0; f < FRAMES; f++) {
        test_check_values_match(test_corner_incoming, set, f, suns, f, 1e-5, 1e-9);
        test_check_values_match(test_corner_incoming, set, f, set_two_threads, f, 0, 0);
    }
    /* Not trivially equal: the frames differ, and the box's shadow darkens part of the floor. */
    size_t count = 0;
    float *first = test_corner_incoming(set, 0, 0, &count), *second = test_corner_incoming(set, 0, 1, NULL);
    CHECK(first && second && count > 0);
    if (first && second) {
        float lowest = first[0], highest = first[0];
        for (size_t k = 0; k < count; k++) {
            lowest = first[k] < lowest ? first[k] : lowest;
            highest = first[k] > highest ? first[k] : highest;
        }
        CHECK(lowest < 0.8f * highest);
        CHECK(memcmp(first, second, count * sizeof *first) != 0);
    }
    free(first);
    free(second);
    animrad_scene_destroy(suns);
    animrad_scene_destroy(set);
    animrad_scene_destroy(set_two_threads);
    for (int k = 0; k < 6; k++)
        test_mesh_free(&meshes[k]);
    return test_finish("test_distant_set");
}
