/* Faces split where a surface hangs just off them (docs/ALGORITHM.md §9b). A 1 x 1 x 0.5 m white
 * room; a 0.3 m lamp 2 cm under its ceiling emits down and, from its back, up into the gap, as the
 * add-on gives a two-sided emitter. Its outline runs through the middle of 0.1 m ceiling faces. The
 * light that leaves the gap is what the floor and walls read beyond the lamp's own. The reference
 * is the same room with a ceiling of 0.025 m faces whose edges follow the lamp's outline, where no
 * face straddles it and nothing is split:
 * - with the straddling faces split, the floor and walls read the reference within 1 %;
 * - with whole faces they read more (a straddling face sends what its part over the lamp took out
 *   of its other part into the room), by more than the split's error;
 * - the fine ceiling splits nothing, the coarse one the faces along the outline;
 * - the residual never grows; 2 threads give bitwise what 1 gives;
 * - the sub-faces' shots replay: a one-frame scene replaying the history (which names them) reads
 *   the same bitwise. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "test_util.h"

enum { COARSE = 10, FINE = 40, WALL_FACES = 10 };

typedef struct room {
    test_mesh walls, ceiling, lamp, back;
    uint32_t face_count;
} room;

static uint32_t add(animrad_scene *scene, room *r, const test_mesh *m, const char *name, int casts_no_shadows)
{
    animrad_mesh_desc desc = test_mesh_desc(m, name);
    desc.casts_no_shadows = (uint8_t)casts_no_shadows;
    r->face_count += m->face_count;
    return test_add_mesh(scene, &desc);
}

/* Mesh 0 the floor and walls, 1 the ceiling of ceiling_n x ceiling_n faces, 2 the lamp, 3 its back. */
static animrad_scene *build(room *r, uint32_t ceiling_n)
{
    memset(r, 0, sizeof *r);
    const double floor_o[3] = {-0.5, -0.5, 0}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 0.5};
    test_mesh_add_grid(&r->walls, floor_o, x, y, WALL_FACES, 0.7f, 0.0f);
    const double west[3] = {-0.5, -0.5, 0}, east[3] = {0.5, -0.5, 0}, south[3] = {-0.5, -0.5, 0},
                 north[3] = {-0.5, 0.5, 0};
    test_mesh_add_grid(&r->walls, west, y, z, WALL_FACES, 0.7f, 0.0f);
    test_mesh_add_grid(&r->walls, east, z, y, WALL_FACES, 0.7f, 0.0f);
    test_mesh_add_grid(&r->walls, south, z, x, WALL_FACES, 0.7f, 0.0f);
    test_mesh_add_grid(&r->walls, north, x, z, WALL_FACES, 0.7f, 0.0f);
    const double ceiling_o[3] = {-0.5, -0.5, 0.5};
    test_mesh_add_grid(&r->ceiling, ceiling_o, y, x, ceiling_n, 0.7f, 0.0f);
    const double lamp_o[3] = {-0.15, -0.15, 0.48}, lamp_u[3] = {0, 0.3, 0}, lamp_v[3] = {0.3, 0, 0};
    test_mesh_add_grid(&r->lamp, lamp_o, lamp_u, lamp_v, 1, 0.0f, 10.0f);
    test_mesh_add_grid(&r->back, lamp_o, lamp_v, lamp_u, 1, 0.0f, 10.0f);
    animrad_scene *scene = test_scene_create(1);
    add(scene, r, &r->walls, "walls", 0);
    add(scene, r, &r->ceiling, "ceiling", 0);
    add(scene, r, &r->lamp, "lamp", 0);
    add(scene, r, &r->back, "lamp back", 1); /* the front blocks light in the same place */
    return scene;
}

static void free_room(room *r)
{
    test_mesh_free(&r->walls);
    test_mesh_free(&r->ceiling);
    test_mesh_free(&r->lamp);
    test_mesh_free(&r->back);
}

static animrad_options converged(uint32_t threads)
{
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-4;
    options.samples = 64;
    options.threads = threads;
    return options;
}

/* The floor and walls' mean corner radiance (red). */
static double walls_mean(animrad_scene *scene)
{
    size_t count = 0;
    float *values = test_corner_radiance(scene, 0, 0, &count);
    double sum = 0;
    for (size_t c = 0; c < count / 3; c++)
        sum += values[3 * c];
    free(values);
    return sum / (double)(count / 3);
}

/* Solves the room; returns the walls' mean and sets *faces to the faces the solve used. */
static double solve(uint32_t ceiling_n, bool whole_faces, uint32_t *faces, uint32_t *scene_faces)
{
    room r;
    animrad_scene *scene = build(&r, ceiling_n);
    animrad_options options = converged(1);
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.whole_faces = whole_faces;
    test_solve_experimental(scene, &options, &experimental);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(test_residual_increases(scene, 0, "room") == 0);
    *faces = stats.faces;
    *scene_faces = r.face_count;
    double mean = walls_mean(scene);
    animrad_scene_destroy(scene);
    free_room(&r);
    return mean;
}

/* Threads and a replay of the history, sub-faces included, in a fresh scene: bitwise alike. */
static void determinism(void)
{
    room r, again;
    animrad_scene *one = build(&r, COARSE), *two = build(&again, COARSE);
    animrad_options options = converged(1);
    options.tolerance = 1e-2;
    test_solve(one, &options);
    options.threads = 2;
    test_solve(two, &options);
    test_check_frames_match(one, 0, two, 0, 0, 0);
    size_t length = 0;
    uint64_t *sequence = test_shooter_sequence(one, UINT32_MAX, &length);
    size_t sub_face_shots = 0;
    for (size_t k = 0; k < length; k++)
        sub_face_shots += (sequence[k] >> 32) >= 4;
    printf("history: %zu shots, %zu of sub-faces\n", length, sub_face_shots);
    CHECK(sub_face_shots > 0);
    animrad_scene *replay = build(&again, COARSE);
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.shooter_sequence = sequence;
    experimental.shooter_sequence_length = length;
    options.threads = 1;
    test_solve_experimental(replay, &options, &experimental);
    test_check_frames_match(one, 0, replay, 0, 0, 0);
    free(sequence);
    animrad_scene_destroy(one);
    animrad_scene_destroy(two);
    animrad_scene_destroy(replay);
    free_room(&r);
    free_room(&again);
}

int main(void)
{
    uint32_t faces = 0, scene_faces = 0;
    double fine = solve(FINE, false, &faces, &scene_faces);
    CHECK(faces == scene_faces);
    double split = solve(COARSE, false, &faces, &scene_faces);
    printf("coarse ceiling: %u faces solved for %u in the scene\n", faces, scene_faces);
    CHECK(faces > scene_faces);
    double whole = solve(COARSE, true, &faces, &scene_faces);
    CHECK(faces == scene_faces);
    double split_error = split / fine - 1, whole_error = whole / fine - 1;
    printf("floor and walls: fine ceiling %.6f; coarse, split %.6f (%+.2f %%); whole faces %.6f (%+.2f %%)\n", fine,
           split, 100 * split_error, whole, 100 * whole_error);
    CHECK(fabs(split_error) <= 0.01);
    CHECK(whole_error > fabs(split_error) + 0.01);
    determinism();
    return test_finish("test_gap_split");
}
