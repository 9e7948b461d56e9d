/* Accuracy case 2, analytic direct light: a square emitter facing down over a diffuse floor grid,
 * nothing else in the scene. With the emitter black (rho 0) and the floor flat (its faces do not
 * see each other), the floor holds direct light only: every floor corner reads
 * rho * L_e * F(point -> square), F from the closed form for a point under a parallel rectangle
 * (test_ff_parallel_rectangle, independent of the library). Bar: 1 % relative RMS over all floor
 * corners, including those right under the emitter's edge and the far ones. */
#include <math.h>
#include <string.h>

#include "test_util.h"

enum { FLOOR_FACES = 24 };

static void direct_light(double height, uint32_t emitter_faces)
{
    const double floor_half = 3.0, lamp_half = 0.5;
    const float floor_reflectance = 0.5f, lamp_emission = 2.0f;
    /* Floor lines every 0.25 units: the emitter's edges at +-0.5 fall on grid lines. */
    const double floor_origin[3] = {-floor_half, -floor_half, 0}, floor_u[3] = {2 * floor_half, 0, 0},
                 floor_v[3] = {0, 2 * floor_half, 0};
    const double lamp_origin[3] = {-lamp_half, -lamp_half, height}, lamp_u[3] = {0, 2 * lamp_half, 0},
                 lamp_v[3] = {2 * lamp_half, 0, 0};
    test_mesh floor = {0}, lamp = {0};
    test_mesh_add_grid(&floor, floor_origin, floor_u, floor_v, FLOOR_FACES, floor_reflectance, 0.0f);
    test_mesh_add_grid(&lamp, lamp_origin, lamp_u, lamp_v, emitter_faces, 0.0f, lamp_emission);
    animrad_scene *scene = test_scene_create(1);
    uint32_t floor_index = test_add_test_mesh(scene, &floor, "floor");
    test_add_test_mesh(scene, &lamp, "lamp");
    test_solve(scene, NULL);

    size_t count = 0;
    float *rgb = test_corner_radiance(scene, floor_index, 0, &count);
    uint32_t *corner_vertex = test_mesh_corner_vertices(&floor);
    /* The emitter corners as stored (floats), so the reference sees the same geometry. */
    const double x0 = lamp.positions[0], y0 = lamp.positions[1], z = lamp.positions[2];
    const double x1 = lamp.positions[3 * (size_t)(lamp.vertex_count - 1)],
                 y1 = lamp.positions[3 * (size_t)(lamp.vertex_count - 1) + 1];
    double squares = 0, worst = 0, worst_edge = 0;
    size_t samples = 0, nonfinite = 0;
    for (uint32_t c = 0; c < floor.corner_count; c++) {
        const float *p = floor.positions + 3 * (size_t)corner_vertex[c];
        double expected = floor_reflectance * lamp_emission *
                          test_ff_parallel_rectangle(z - p[2], x0 - p[0], x1 - p[0], y0 - p[1], y1 - p[1]);
        for (int a = 0; a < 3; a++) {
            double error = (rgb[3 * (size_t)c + a] - expected) / expected;
            nonfinite += !isfinite(error);
            squares += error * error;
            samples++;
            worst = fmax(worst, fabs(error));
            if (fabs(fabs(p[0]) - lamp_half) < 1e-6 && fabs(p[1]) <= lamp_half)
                worst_edge = fmax(worst_edge, fabs(error));
        }
    }
    double rms = sqrt(squares / (double)samples);
    printf("direct light, emitter %u x %u faces at height %g: relative RMS %.3g%%, worst %.3g%%, worst under the "
           "edge %.3g%%\n",
           emitter_faces, emitter_faces, height, 100 * rms, 100 * worst, 100 * worst_edge);
    CHECK(nonfinite == 0);
    CHECK(rms <= 0.01);
    free(corner_vertex);
    free(rgb);
    animrad_scene_destroy(scene);
    test_mesh_free(&floor);
    test_mesh_free(&lamp);
}

int main(void)
{
    direct_light(1.0, 1);
    direct_light(1.0, 4);
    direct_light(0.1, 2); /* close: the floor under the emitter sees it over almost a hemisphere */
    return test_finish("test_accuracy_direct");
}
