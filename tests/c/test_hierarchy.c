/* The hierarchical shot (docs/ALGORITHM.md §10a): patches of faces that keep their own radiance.
 * At its tightest (every receiver takes every face alone) it is single-face shooting; at the
 * default it converges close to it; and shots of patches never create energy, in a bright room
 * with an occluder where the energy bound and the refinement both work. The same for curved
 * clusters (§4), on a flat-shaded torus whose inner side lights itself. The reference is always
 * single-face shooting converged, never a patch solution. */
#include <math.h>
#include <stdbool.h>

#include "animrad_experimental.h"
#include "test_util.h"

#define WALL_FACES 8
#define TOLERANCE 1e-5

/* sqrt(sum (a - b)^2 / sum b^2) over every corner value of every mesh in frame 0. */
static double relative_rms(animrad_scene *a, animrad_scene *b)
{
    double squared = 0, reference = 0;
    for (uint32_t mesh = 0; mesh < animrad_scene_mesh_count(a); mesh++) {
        size_t count = 0;
        float *va = test_corner_radiance(a, mesh, 0, &count);
        float *vb = test_corner_radiance(b, mesh, 0, NULL);
        for (size_t k = 0; k < count; k++) {
            squared += ((double)va[k] - vb[k]) * ((double)va[k] - vb[k]);
            reference += (double)vb[k] * vb[k];
        }
        free(va);
        free(vb);
    }
    return sqrt(squared / reference);
}

/* scene solved to TOLERANCE with patches of up to patch_faces faces, the given opening (0: the
 * default) and, when flat, coplanar patches alone. */
static animrad_scene *solve_to_tolerance(animrad_scene *scene, uint32_t patch_faces, double opening, bool flat,
                                         uint64_t *out_shots)
{
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = TOLERANCE;
    options.patch_faces = patch_faces;
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.opening = opening;
    experimental.flat_patches = flat;
    test_solve_experimental(scene, &options, &experimental);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.residual <= TOLERANCE);
    *out_shots = stats.shots;
    return scene;
}

/* The room with its crate and glowing object. */
static animrad_scene *solve_room(uint32_t patch_faces, double opening, uint64_t *out_shots)
{
    return solve_to_tolerance(test_room_scene(WALL_FACES, 1, TEST_OBJECT_STATIC, 0), patch_faces, opening, false,
                              out_shots);
}

/* A room of 8 x 8 faces a wall lit by its ceiling's middle and, floating in it, tilted, a
 * flat-shaded torus (16 x 8 quads, none coplanar with another). */
static animrad_scene *solve_torus_room(uint32_t patch_faces, double opening, bool flat, uint64_t *out_shots)
{
    test_mesh room = {0}, torus = {0};
    const double lo[3] = {0, 0, 0}, hi[3] = {4, 4, 3}, center[3] = {2, 2, 1};
    test_mesh_add_box(&room, lo, hi, WALL_FACES, 0.6f, 0.0f);
    for (uint32_t j = WALL_FACES / 4; j < WALL_FACES - WALL_FACES / 4; j++) /* the ceiling's middle */
        for (uint32_t i = WALL_FACES / 4; i < WALL_FACES - WALL_FACES / 4; i++)
            for (int c = 0; c < 3; c++)
                room.emission[3 * (size_t)(WALL_FACES * WALL_FACES + j * WALL_FACES + i) + c] = 1.0f;
    test_mesh_add_torus(&torus, center, 0.8, 0.35, 16, 8, 0.8f, 0.0f);
    for (uint32_t v = 0; v < torus.vertex_count; v++) { /* tilted about x by 0.5 rad */
        float *p = torus.positions + 3 * (size_t)v;
        double y = p[1] - center[1], z = p[2] - center[2];
        p[1] = (float)(center[1] + cos(0.5) * y - sin(0.5) * z);
        p[2] = (float)(center[2] + sin(0.5) * y + cos(0.5) * z);
    }
    for (uint32_t k = 0; k < torus.corner_count; k++) {
        float *n = torus.corner_normals + 3 * (size_t)k;
        double y = n[1], z = n[2];
        n[1] = (float)(cos(0.5) * y - sin(0.5) * z);
        n[2] = (float)(sin(0.5) * y + cos(0.5) * z);
    }
    animrad_scene *scene = test_scene_create(1);
    test_add_test_mesh(scene, &room, "room");
    test_add_test_mesh(scene, &torus, "torus");
    test_mesh_free(&room);
    test_mesh_free(&torus);
    return solve_to_tolerance(scene, patch_faces, opening, flat, out_shots);
}

/* Curved clusters against single faces, and against coplanar patches alone. */
static void test_curved_clusters(void)
{
    uint64_t face_shots, flat_shots, tight_shots, default_shots;
    animrad_scene *faces = solve_torus_room(1, 0, false, &face_shots);
    animrad_scene *flat = solve_torus_room(0, 0, true, &flat_shots);
    animrad_scene *tight = solve_torus_room(0, 1e-9, false, &tight_shots);
    animrad_scene *clustered = solve_torus_room(0, 0, false, &default_shots);
    double flat_error = relative_rms(flat, faces), tight_error = relative_rms(tight, faces);
    double default_error = relative_rms(clustered, faces);
    printf("torus room: single faces %llu shots; coplanar patches only %llu shots, %.4f%% RMS; curved clusters at "
           "the tightest opening %llu shots, %.4f%%; at the default %llu shots, %.4f%%\n",
           (unsigned long long)face_shots, (unsigned long long)flat_shots, 100 * flat_error,
           (unsigned long long)tight_shots, 100 * tight_error, (unsigned long long)default_shots, 100 * default_error);
    CHECK(tight_error <= 3e-3);
    CHECK(default_error <= 5e-3); /* issue 13: within 0.5 % RMS of single faces */
    CHECK(default_shots * 2 < flat_shots);
    CHECK(test_residual_increases(clustered, 1e-9, "torus room") == 0);
    animrad_scene_destroy(faces);
    animrad_scene_destroy(flat);
    animrad_scene_destroy(tight);
    animrad_scene_destroy(clustered);
}

int main(void)
{
    uint64_t face_shots, tight_shots, default_shots;
    animrad_scene *faces = solve_room(1, 0, &face_shots);
    animrad_scene *tight = solve_room(64, 1e-9, &tight_shots);
    animrad_scene *hierarchical = solve_room(0, 0, &default_shots);
    double tight_error = relative_rms(tight, faces), default_error = relative_rms(hierarchical, faces);
    printf("single faces: %llu shots; patches at the tightest opening: %llu shots, %.4f%% RMS from single faces; "
           "at the default: %llu shots, %.4f%%\n",
           (unsigned long long)face_shots, (unsigned long long)tight_shots, 100 * tight_error,
           (unsigned long long)default_shots, 100 * default_error);
    /* The same rays and exact form factors face by face; what differs is the energy each face
     * takes, integrated over the patch's outline and shared as its corners see the patch's faces
     * (§10a), the shot order, and the ray offsets (a fraction of the patch's size). Measured:
     * 0.12 % and 0.14 %. */
    CHECK(tight_error <= 3e-3);
    CHECK(default_error <= 5e-3);
    CHECK(default_shots * 4 < face_shots);
    /* Bright walls and an occluder: no shot of a patch may add energy. */
    CHECK(test_residual_increases(hierarchical, 1e-9, "hierarchical room") == 0);
    animrad_scene_destroy(faces);
    animrad_scene_destroy(tight);
    animrad_scene_destroy(hierarchical);
    test_curved_clusters();
    return test_finish("test_hierarchy");
}
