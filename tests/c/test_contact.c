/* What rests on a face (docs/ALGORITHM.md §9a). A 2 x 2 m floor of one face, reflectance 0.5, under a
 * sun from the +x side; a black solid box 0.2 m tall stands on its left half (its shadow falls on
 * the part it covers). A sensor plane above them (facing down, casting no shadows, reflecting
 * nothing) reads the light the floor reflects. The floor's right half alone beside the same box is
 * what the open half sends:
 * - the box standing on the floor (the floor under it is inside a closed mesh): the sensor reads
 *   what it reads over the half floor, within 3 % (measured 1.4 %; before, half the floor's light
 *   went into the box);
 * - the box a millimetre above the floor (a gap far thinner than the face): the same;
 * - without the box the sensor reads about twice as much (it reads the floor's light);
 * - the box's sides are separate grids (split vertices at its edges): it closes by its positions;
 * - the box sliding over a 4 x 4 floor (covering whole faces, then halves of faces), its frames
 *   replayed in scenes of one frame, where it is static: bitwise the same (what a moving mesh covers
 *   is measured frame by frame);
 * - a 40 x 40 floor under the same box: 2 threads give bitwise what 1 gives. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

typedef enum floor_kind { WHOLE_FLOOR, HALF_FLOOR } floor_kind;

#define NO_BOX (-1.0) /* a box_lift: no box */

typedef struct parts {
    test_mesh floor, box, sensor;
} parts;

/* Mesh 0 the sensor, then the box (its bottom box_lift above the floor, or NO_BOX) and the floor
 * (unless NO_FLOOR); the sun. */
static animrad_scene *build(parts *p, floor_kind floor, double box_lift, uint32_t floor_n)
{
    static const float sun_direction[3] = {-0.2f, 0.0f, -1.0f}, sun_intensity[3] = {1.0f, 1.0f, 1.0f};
    const double sensor_origin[3] = {-1, -1, 1}, sensor_u[3] = {0, 2, 0}, sensor_v[3] = {2, 0, 0};
    const double box_lo[3] = {-1.5, -1.5, box_lift}, box_hi[3] = {0, 1.5, 0.2};
    memset(p, 0, sizeof *p);
    test_mesh_add_grid(&p->sensor, sensor_origin, sensor_u, sensor_v, 4, 0.0f, 0.0f);
    animrad_scene *scene = test_scene_create(1);
    animrad_mesh_desc sensor = test_mesh_desc(&p->sensor, "sensor");
    sensor.casts_no_shadows = 1;
    test_add_mesh(scene, &sensor);
    animrad_light_desc sun = {.name = "sun", .type = ANIMRAD_LIGHT_SUN, .direction = sun_direction,
                              .intensity = sun_intensity};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    if (box_lift != NO_BOX) {
        test_mesh_add_solid_box(&p->box, box_lo, box_hi, 1, 0.0f, 0.0f);
        test_add_test_mesh(scene, &p->box, "box");
    }
    {
        double origin[3] = {floor == HALF_FLOOR ? 0 : -1, -1, 0}, u[3] = {floor == HALF_FLOOR ? 1 : 2, 0, 0},
               v[3] = {0, 2, 0};
        test_mesh_add_grid(&p->floor, origin, u, v, floor_n, 0.5f, 0.0f);
        test_add_test_mesh(scene, &p->floor, "floor");
    }
    return scene;
}

static void free_parts(parts *p)
{
    test_mesh_free(&p->floor);
    test_mesh_free(&p->box);
    test_mesh_free(&p->sensor);
}

/* The mean incoming light over the sensor's corners after a converged solve. */
static double sensor_light(floor_kind floor, double box_lift)
{
    parts p;
    animrad_scene *scene = build(&p, floor, box_lift, 1);
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-6;
    options.samples = 64;
    test_solve(scene, &options);
    size_t count = 0;
    float *in = test_corner_incoming(scene, 0, 0, &count);
    double sum = 0;
    for (size_t k = 0; in && k < count; k++)
        sum += in[k];
    free(in);
    animrad_scene_destroy(scene);
    free_parts(&p);
    return count ? sum / (double)count : 0;
}

static void check_floor_under_a_box(void)
{
    double half = sensor_light(HALF_FLOOR, 0), standing = sensor_light(WHOLE_FLOOR, 0);
    double lifted = sensor_light(WHOLE_FLOOR, 1e-3), open = sensor_light(WHOLE_FLOOR, NO_BOX);
    printf("sensor: half floor %.6f, whole floor under the box %.6f, box 1 mm above %.6f, no box %.6f\n", half,
           standing, lifted, open);
    CHECK(open > 1.5 * half); /* the sensor reads the floor's light */
    CHECK_NEAR(standing, half, 0.03 * half); /* measured 1.4 %: the samples' noise */
    CHECK_NEAR(lifted, half, 0.03 * half);
}

/* The box sliding over a 4 x 4 floor of 0.5 m faces: in frame 0 its sides stand on the faces' edges,
 * in frame 1 across the middle of faces; replayed frame by frame. */
static void check_moving_box(void)
{
    const double offsets[2][3] = {{0.5, 0, 0}, {0.75, 0, 0}};
    parts p;
    animrad_scene *scene = test_scene_create(2);
    const double sensor_origin[3] = {-1, -1, 1}, sensor_u[3] = {0, 2, 0}, sensor_v[3] = {2, 0, 0};
    const double box_lo[3] = {-1.5, -1.5, 0}, box_hi[3] = {0, 1.5, 0.2};
    const double floor_origin[3] = {-1, -1, 0}, floor_u[3] = {2, 0, 0}, floor_v[3] = {0, 2, 0};
    static const float sun_direction[3] = {-0.2f, 0.0f, -1.0f}, sun_intensity[3] = {1.0f, 1.0f, 1.0f};
    memset(&p, 0, sizeof p);
    test_mesh_add_grid(&p.sensor, sensor_origin, sensor_u, sensor_v, 4, 0.0f, 0.0f);
    test_mesh_add_solid_box(&p.box, box_lo, box_hi, 1, 0.3f, 0.0f);
    test_mesh_add_grid(&p.floor, floor_origin, floor_u, floor_v, 4, 0.5f, 0.0f);
    animrad_mesh_desc sensor = test_mesh_desc(&p.sensor, "sensor");
    sensor.casts_no_shadows = 1;
    test_add_mesh(scene, &sensor);
    float *positions = test_frames_translated(p.box.positions, p.box.vertex_count, 2, offsets);
    float *normals = test_frames_repeated(p.box.corner_normals, 3 * (size_t)p.box.corner_count, 2);
    animrad_mesh_desc box = test_mesh_desc(&p.box, "box");
    box.positions = positions;
    box.corner_normals = normals;
    box.positions_per_frame = 1;
    test_add_mesh(scene, &box);
    test_add_test_mesh(scene, &p.floor, "floor");
    animrad_light_desc sun = {.name = "sun", .type = ANIMRAD_LIGHT_SUN, .direction = sun_direction,
                              .intensity = sun_intensity};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    animrad_options replay = test_replay_options();
    replay.max_shots = 60;
    test_solve_whole_faces(scene, &replay);
    test_check_frames_replayed(scene);
    free(positions);
    free(normals);
    animrad_scene_destroy(scene);
    free_parts(&p);
}

static void check_threads(void)
{
    parts p1, p2;
    animrad_scene *one = build(&p1, WHOLE_FLOOR, 0, 40), *two = build(&p2, WHOLE_FLOOR, 0, 40);
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-3;
    options.threads = 1;
    test_solve(one, &options);
    options.threads = 2;
    test_solve(two, &options);
    test_check_frames_match(one, 0, two, 0, 0, 0);
    animrad_scene_destroy(one);
    animrad_scene_destroy(two);
    free_parts(&p1);
    free_parts(&p2);
}

int main(void)
{
    check_floor_under_a_box();
    check_moving_box();
    check_threads();
    return test_finish("test_contact");
}
