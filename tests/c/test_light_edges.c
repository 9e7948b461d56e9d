/* A light's hard shadow edge across a face (docs/ALGORITHM.md §9): the face takes the light of its
 * lit part, not of its lit corners. A 4 x 4 floor of 1 m faces (reflectance 0.5) under a sun
 * straight down, half shaded by a plate 1 m above whose edge casts the shadow's edge at x = 0.25,
 * a quarter of the way into a column of faces: 7 m^2 of the floor are lit. After the sun's shot
 * the unshot power is rho * 3 channels * 7 m^2 / pi, within the sub-triangle rule's error; by the
 * floor's lit corners alone it would be 6 m^2, 14 % less. With the sun moving over two frames
 * (the edge at x = 0.25, then at x = 0.5) on a floor of 40 x 40 faces, each frame reads bitwise
 * what a scene of that frame alone reads replaying the same shots, and two threads (enough
 * receivers to share the work) read bitwise what one reads. */
#include <math.h>
#include <stdlib.h>

#include "test_util.h"

#define PI 3.14159265358979323846
#define FLOOR_REFLECTANCE 0.5
#define LIT_AREA 7.0
/* The midpoint rule on 3 x 3 sub-triangles resolves the edge to a third of a triangle's width. */
#define LIT_AREA_TOLERANCE 0.2
#define REPLAY_SHOTS 200

static animrad_scene *build(test_mesh *floor, test_mesh *plate, uint32_t frames, uint32_t floor_faces)
{
    const double floor_origin[3] = {-2, -2, 0}, floor_u[3] = {4, 0, 0}, floor_v[3] = {0, 4, 0};
    /* Facing down (u x v = -z): the sun reaches only its back, the floor's light its front. */
    const double plate_origin[3] = {-3, -3, 1}, plate_u[3] = {0, 6, 0}, plate_v[3] = {3.25, 0, 0};
    test_mesh_add_grid(floor, floor_origin, floor_u, floor_v, floor_faces, (float)FLOOR_REFLECTANCE, 0.0f);
    test_mesh_add_grid(plate, plate_origin, plate_u, plate_v, 1, 0.5f, 0.0f);
    animrad_scene *scene = test_scene_create(frames);
    test_add_test_mesh(scene, floor, "floor");
    test_add_test_mesh(scene, plate, "plate");
    /* Straight down; then leaning towards +x so the edge falls at x = 0.5. */
    const float direction[6] = {0, 0, -1, 0.2425356f, 0, -0.9701425f};
    const float intensity[3] = {1, 1, 1};
    animrad_light_desc sun = {.name = "sun", .type = ANIMRAD_LIGHT_SUN, .direction = direction,
                              .intensity = intensity, .transform_per_frame = frames > 1};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    return scene;
}

int main(void)
{
    test_mesh floor = {0}, plate = {0}, floor2 = {0}, plate2 = {0};
    animrad_scene *one = build(&floor, &plate, 1, 4);
    /* Replaying the plate's face, which the sun leaves dark, shoots nothing: that record's residual
     * is the unshot power the light left. */
    const uint64_t dark = animrad_face_id(1, 0);
    test_solve_sequence(one, NULL, &dark, 1);
    size_t count = 0;
    animrad_shot_record *history = test_history(one, &count);
    CHECK(count == 1);
    if (count == 1) {
        double lit = history[0].residual * PI / (3 * FLOOR_REFLECTANCE);
        printf("lit area taken by the floor: %.4f m^2 (exact %.1f, by lit corners 6.0)\n", lit, LIT_AREA);
        CHECK(fabs(lit - LIT_AREA) <= LIT_AREA_TOLERANCE);
    }
    free(history);

    animrad_scene *two = build(&floor2, &plate2, 2, 40);
    animrad_options replay = test_replay_options();
    replay.max_shots = REPLAY_SHOTS;
    test_solve_whole_faces(two, &replay);
    test_check_frames_replayed(two);
    const uint32_t frames[2] = {0, 1};
    animrad_scene *threaded = test_scene_frames(two, frames, 2);
    replay.threads = 2;
    test_solve_whole_faces(threaded, &replay);
    for (uint32_t f = 0; f < 2; f++)
        test_check_frames_match(two, f, threaded, f, 0, 0);
    animrad_scene_destroy(threaded);
    animrad_scene_destroy(one);
    animrad_scene_destroy(two);
    test_mesh_free(&floor);
    test_mesh_free(&plate);
    test_mesh_free(&floor2);
    test_mesh_free(&plate2);
    return test_finish("test_light_edges");
}
