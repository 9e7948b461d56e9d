/* Accuracy case 9, dynamic range: two emitters 1e6 apart in brightness. The stopping rule is
 * relative, so the dim emitter's light must still be resolved: compared with a solve of its scene
 * alone, within 1 %.
 *   - separate frames: one room, the lamp emits 1e6 in frame 0 and 1 in frame 1;
 *   - separate rooms: two closed rooms in one frame, one lit by 1e6, the other by 1 (the rule is
 *     relative per independent part of the frame), plain and with overshooting and the ambient term
 *     (each room's ambient light from its own unshot light).
 * Case 10, long runs: 100,000 shots on a tiny closed box (rho 0.99, so the unshot light is still
 * far from underflowing) stay finite and match the solve converged to 1e-9 within 1e-5. */
#include <math.h>
#include <string.h>

#include "test_util.h"

static const double room_lo[3] = {0, 0, 0}, room_hi[3] = {2, 2, 2};

/* A room with a lamp under its ceiling, both shifted by x_offset. */
static void add_room(test_mesh *room, test_mesh *lamp, double x_offset, float emission)
{
    const double lo[3] = {room_lo[0] + x_offset, room_lo[1], room_lo[2]},
                 hi[3] = {room_hi[0] + x_offset, room_hi[1], room_hi[2]};
    const double lamp_origin[3] = {0.75 + x_offset, 0.75, 1.9}, lamp_u[3] = {0, 0.5, 0}, lamp_v[3] = {0.5, 0, 0};
    test_mesh_add_box(room, lo, hi, 3, 0.6f, 0.0f);
    test_mesh_add_grid(lamp, lamp_origin, lamp_u, lamp_v, 1, 0.0f, emission);
}

static animrad_options solve_options(int ambient)
{
    animrad_options options;
    animrad_options_init(&options);
    options.threads = 1;
    options.ambient = ambient != 0;
    /* Single faces: the bright and dim rooms' faces have other sample patterns than the reference
     * room's, and a patch's fewer rays per face would put that noise into the comparison. */
    options.patch_faces = 1;
    return options; /* the default tolerance, 1e-3: the rule under test */
}

/* Overshooting goes with the ambient term. */
static animrad_experimental_options overshooting(int ambient)
{
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.overshoot = ambient != 0;
    return experimental;
}

/* The largest relative difference between mesh a_mesh of a in frame a_frame and mesh b_mesh of b
 * (frame 0), scaled by b_scale. */
static double worst_difference(animrad_scene *a, uint32_t a_mesh, uint32_t a_frame, animrad_scene *b,
                               uint32_t b_mesh, double b_scale)
{
    size_t count = 0;
    float *va = test_corner_radiance(a, a_mesh, a_frame, &count);
    float *vb = test_corner_radiance(b, b_mesh, 0, NULL);
    double worst = 0;
    for (size_t k = 0; k < count; k++) {
        double expected = b_scale * vb[k];
        double error = fabs(va[k] - expected) / fmax(fabs(expected), 1e-30);
        worst = isnan(error) ? INFINITY : fmax(worst, error);
    }
    free(va);
    free(vb);
    return worst;
}

/* The room lit by its lamp alone: what each part of the two-emitter scenes must read, scaled. */
static animrad_scene *solve_reference(const test_mesh *room, const test_mesh *lamp, uint32_t *room_index,
                                      int ambient)
{
    animrad_options options = solve_options(ambient);
    animrad_experimental_options experimental = overshooting(ambient);
    animrad_scene *reference = test_scene_create(1);
    *room_index = test_add_test_mesh(reference, room, "room");
    test_add_test_mesh(reference, lamp, "lamp");
    test_solve_experimental(reference, &options, &experimental);
    return reference;
}

static void dynamic_range(void)
{
    test_mesh room = {0}, lamp = {0};
    add_room(&room, &lamp, 0, 1.0f);
    animrad_options options = solve_options(0);
    uint32_t room_index = 0;
    animrad_scene *reference = solve_reference(&room, &lamp, &room_index, 0);

    /* Separate frames. */
    animrad_scene *frames = test_scene_create(2);
    test_add_test_mesh(frames, &room, "room");
    float *emission = test_frames_repeated(lamp.emission, 3 * (size_t)lamp.face_count, 2);
    for (uint32_t k = 0; k < 3 * lamp.face_count; k++)
        emission[k] *= 1e6f;
    animrad_mesh_desc desc = test_mesh_desc(&lamp, "lamp");
    desc.emission = emission;
    desc.emission_per_frame = 1;
    test_add_mesh(frames, &desc);
    test_solve(frames, &options);
    double bright = worst_difference(frames, room_index, 0, reference, room_index, 1e6);
    double dim = worst_difference(frames, room_index, 1, reference, room_index, 1);
    printf("dynamic range, separate frames: worst relative error %.3g%% in the bright frame, %.3g%% in the dim one\n",
           100 * bright, 100 * dim);
    CHECK(bright <= 0.01);
    CHECK(dim <= 0.01);

    free(emission);
    animrad_scene_destroy(frames);
    animrad_scene_destroy(reference);
    test_mesh_free(&room);
    test_mesh_free(&lamp);
}

static void dynamic_range_rooms(int ambient)
{
    test_mesh room = {0}, lamp = {0}, other_room = {0}, dim_lamp = {0};
    add_room(&room, &lamp, 0, 1.0f);
    add_room(&other_room, &dim_lamp, 3, 1.0f);
    animrad_options options = solve_options(ambient);
    animrad_experimental_options experimental = overshooting(ambient);
    uint32_t room_index = 0;
    animrad_scene *reference = solve_reference(&room, &lamp, &room_index, ambient);

    animrad_scene *rooms = test_scene_create(1);
    test_add_test_mesh(rooms, &room, "room");
    animrad_mesh_desc desc = test_mesh_desc(&lamp, "lamp");
    float *emission = test_frames_repeated(lamp.emission, 3 * (size_t)lamp.face_count, 1);
    for (uint32_t k = 0; k < 3 * lamp.face_count; k++)
        emission[k] *= 1e6f;
    desc.emission = emission;
    test_add_mesh(rooms, &desc);
    uint32_t dim_room_index = test_add_test_mesh(rooms, &other_room, "dim room");
    test_add_test_mesh(rooms, &dim_lamp, "dim lamp");
    test_solve_experimental(rooms, &options, &experimental);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK(animrad_get_stats(rooms, &stats) == ANIMRAD_OK);
    double bright = worst_difference(rooms, room_index, 0, reference, room_index, 1e6);
    double dim = worst_difference(rooms, dim_room_index, 0, reference, room_index, 1);
    printf("dynamic range, separate rooms%s: %llu shots, worst relative error %.3g%% in the bright room, %.3g%% in "
           "the dim one\n",
           ambient ? " (overshooting, ambient term)" : "", (unsigned long long)stats.shots,
           100 * bright, 100 * dim);
    CHECK(bright <= 0.01);
    CHECK(dim <= 0.01);
    free(emission);

    animrad_scene_destroy(reference);
    animrad_scene_destroy(rooms);
    test_mesh_free(&room);
    test_mesh_free(&lamp);
    test_mesh_free(&other_room);
    test_mesh_free(&dim_lamp);
}

static void long_run(void)
{
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    test_mesh box = {0};
    test_mesh_add_box(&box, lo, hi, 1, 0.99f, 1.0f);
    animrad_scene *converged = test_scene_create(1), *long_scene = test_scene_create(1);
    uint32_t mesh = test_add_test_mesh(converged, &box, "box");
    test_add_test_mesh(long_scene, &box, "box");
    animrad_options options = solve_options(0);
    options.tolerance = 1e-9;
    test_solve(converged, &options);
    options.tolerance = 0;
    options.max_shots = 100000;
    test_solve(long_scene, &options);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(long_scene, &stats));
    CHECK(stats.shots == 100000);
    size_t count = 0, nonfinite = 0;
    float *rgb = test_corner_radiance(long_scene, mesh, 0, &count);
    for (size_t k = 0; k < count; k++)
        nonfinite += !isfinite(rgb[k]);
    double worst = worst_difference(long_scene, mesh, 0, converged, mesh, 1);
    printf("long run: %llu shots, final residual %.3g, worst relative difference from the converged solve %.3g, "
           "corner %.9g (E / (1 - rho) = 100)\n",
           (unsigned long long)stats.shots, stats.residual, worst, (double)rgb[0]);
    CHECK(nonfinite == 0);
    CHECK(worst <= 1e-5);
    free(rgb);
    animrad_scene_destroy(converged);
    animrad_scene_destroy(long_scene);
    test_mesh_free(&box);
}

int main(void)
{
    dynamic_range();
    dynamic_range_rooms(0);
    dynamic_range_rooms(1);
    long_run();
    return test_finish("test_accuracy_range");
}
