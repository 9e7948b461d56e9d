/* The hierarchical shot (docs/ALGORITHM.md §10a): patches of faces that keep their own radiance.
 * At its tightest (every receiver takes every face alone) it is single-face shooting; at the
 * default it converges close to it; and shots of patches never create energy, in a bright room
 * with an occluder where the energy bound and the refinement both work. The reference is always
 * single-face shooting converged, never a patch solution. */
#include <math.h>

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

/* The room with its crate and glowing object, solved to TOLERANCE with patches of up to
 * patch_faces faces and the given opening (0: the default). */
static animrad_scene *solve_room(uint32_t patch_faces, double opening, uint64_t *out_shots)
{
    animrad_scene *scene = test_room_scene(WALL_FACES, 1, TEST_OBJECT_STATIC, 0);
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = TOLERANCE;
    options.patch_faces = patch_faces;
    animrad_experimental_options experimental;
    animrad_experimental_options_init(&experimental);
    experimental.opening = opening;
    test_solve_experimental(scene, &options, &experimental);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.residual <= TOLERANCE);
    *out_shots = stats.shots;
    return scene;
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
    return test_finish("test_hierarchy");
}
