/* Accuracy case 28, a part far dimmer than what lights it (docs/ALGORITHM.md §11): a closed 2 m room
 * (reflectance 0.7) whose only light comes through a 1 m window from a bright outside (a 30 m
 * closed world of reflectance 0.8 lit by a wall-sized panel). The outside holds nearly all the
 * unshot power, so measured against its part's power alone the solve stopped while the room's own
 * interreflections were still largely unshot. Each mesh is also held to its own light: at the
 * Medium preset's tolerance, 0.02, the room's mean is within 3 % of the converged one, where the
 * part's rule alone left it 40 % dark. The residual never grows. */
#include <math.h>

#include "test_util.h"

/* The room's wall at x = 0 around the window y, z in [0.5, 1.5], facing in (+x). */
static void add_window_wall(test_mesh *room)
{
    /* Each piece: y, z of its corner, its width along y and height along z. */
    const double pieces[4][4] = {{0, 0, 2, 0.5}, {0, 1.5, 2, 0.5}, {0, 0.5, 0.5, 1}, {1.5, 0.5, 0.5, 1}};
    for (int k = 0; k < 4; k++) {
        const double origin[3] = {0, pieces[k][0], pieces[k][1]};
        const double edge_u[3] = {0, pieces[k][2], 0}, edge_v[3] = {0, 0, pieces[k][3]};
        test_mesh_add_grid(room, origin, edge_u, edge_v, 2, 0.7f, 0.0f);
    }
}

static animrad_scene *build(void)
{
    test_mesh room = {0}, world = {0}, panel = {0};
    /* The room's other five walls, facing in: the box's walls less the one at x = 0. */
    const double x1[3] = {2, 0, 0}, y2[3] = {0, 2, 0}, z2[3] = {0, 0, 2}, at_x[3] = {2, 0, 0};
    const double origin[3] = {0, 0, 0}, top[3] = {0, 0, 2}, back[3] = {0, 2, 0};
    test_mesh_add_grid(&room, at_x, z2, y2, 4, 0.7f, 0.0f);  /* x = 2, facing -x */
    test_mesh_add_grid(&room, origin, x1, y2, 4, 0.7f, 0.0f); /* floor, facing +z */
    test_mesh_add_grid(&room, top, y2, x1, 4, 0.7f, 0.0f);    /* ceiling, facing -z */
    test_mesh_add_grid(&room, origin, z2, x1, 4, 0.7f, 0.0f); /* y = 0, facing +y */
    test_mesh_add_grid(&room, back, x1, z2, 4, 0.7f, 0.0f);   /* y = 2, facing -y */
    add_window_wall(&room);
    const double lo[3] = {-28, -14, -14}, hi[3] = {2.1, 16, 16};
    test_mesh_add_box(&world, lo, hi, 6, 0.8f, 0.0f);
    const double panel_origin[3] = {-20, -10, -10}, panel_u[3] = {0, 20, 0}, panel_v[3] = {0, 0, 20};
    test_mesh_add_grid(&panel, panel_origin, panel_u, panel_v, 1, 0.0f, 1.0f); /* facing +x */
    animrad_scene *scene = test_scene_create(1);
    test_add_test_mesh(scene, &room, "room");
    test_add_test_mesh(scene, &world, "world");
    test_add_test_mesh(scene, &panel, "panel");
    test_mesh_free(&room);
    test_mesh_free(&world);
    test_mesh_free(&panel);
    return scene;
}

static double mean_radiance(animrad_scene *scene, uint32_t mesh)
{
    size_t count = 0;
    float *values = test_corner_radiance(scene, mesh, 0, &count);
    double sum = 0;
    for (size_t k = 0; k < count; k++) /* count floats: three a corner */
        sum += values[k];
    free(values);
    return count ? sum / (double)count : 0;
}

static animrad_scene *solve(double tolerance, uint8_t ambient)
{
    animrad_scene *scene = build();
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = tolerance;
    options.ambient = ambient;
    test_solve(scene, &options);
    return scene;
}

int main(void)
{
    animrad_scene *converged = solve(1e-6, 0), *medium = solve(0.02, 1);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(medium, &stats));
    double reference = mean_radiance(converged, 0), room = mean_radiance(medium, 0);
    double outside = mean_radiance(converged, 1);
    printf("room %.5f against %.5f converged (%+.2f %%), outside %.4f; %llu shots\n", room, reference,
           100 * (room / reference - 1), outside, (unsigned long long)stats.shots);
    CHECK(reference > 0 && reference < 0.2 * outside); /* the room is the dim part */
    CHECK(fabs(room / reference - 1) <= 0.03);
    CHECK(test_residual_increases(medium, 1e-9, "room behind a window") == 0);
    animrad_scene_destroy(converged);
    animrad_scene_destroy(medium);
    return test_finish("test_dim_parts");
}
