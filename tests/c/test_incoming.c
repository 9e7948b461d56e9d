/* animrad_get_corner_incoming: the light falling on each corner before its face's reflectance,
 * what the add-on multiplies by a texture per pixel.
 *   - A lone floor under one sun: incoming reads I cos(theta) / pi exactly (nothing else lights it).
 *   - A room whose faces differ in reflectance, with an emissive ceiling patch and a box: every
 *     corner's radiance is its face's emission + reflectance * incoming, with and without the
 *     ambient term, to float rounding.
 *   - The query's checks: before a solve, a mesh or frame out of range, a short output. */
#include <math.h>
#include <string.h>

#include "test_util.h"

#define PI 3.14159265358979323846

static void lone_floor_under_a_sun(void)
{
    const double origin[3] = {-1, -1, 0}, u[3] = {2, 0, 0}, v[3] = {0, 2, 0};
    const float direction[3] = {0.6f, 0, -0.8f}, intensity[3] = {2.0f, 1.0f, 0.5f};
    test_mesh floor;
    memset(&floor, 0, sizeof floor);
    test_mesh_add_grid(&floor, origin, u, v, 3, 0.5f, 0.0f);
    animrad_scene *scene = test_scene_create(1);
    test_add_test_mesh(scene, &floor, "floor");
    animrad_light_desc sun = {.type = ANIMRAD_LIGHT_SUN, .direction = direction, .intensity = intensity};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    float probe[3];
    CHECK(animrad_get_corner_incoming(scene, 0, 0, probe, 3) == ANIMRAD_ERROR_STATE);
    test_solve(scene, NULL);
    float *in = test_corner_incoming(scene, 0, 0, NULL);
    double cos_theta = 0.8 / sqrt(0.6 * 0.6 + 0.8 * 0.8);
    for (uint32_t k = 0; k < floor.corner_count; k++)
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(in[3 * k + c], intensity[c] * cos_theta / PI, 1e-6);
    free(in);
    animrad_scene_destroy(scene);
    test_mesh_free(&floor);
}

/* Radiance = emission + reflectance * incoming at every corner of every mesh. */
static void check_radiance_from_incoming(animrad_scene *scene, const test_mesh *meshes, uint32_t count)
{
    double largest = 0;
    for (uint32_t i = 0; i < count; i++) {
        const test_mesh *m = &meshes[i];
        size_t n;
        float *radiance = test_corner_radiance(scene, i, 0, &n);
        float *in = test_corner_incoming(scene, i, 0, NULL);
        for (uint32_t t = 0; t < m->triangle_count; t++) {
            uint32_t face = m->triangle_faces[t];
            for (int v = 0; v < 3; v++) {
                uint32_t corner = m->triangle_corners[3 * t + v];
                for (int c = 0; c < 3; c++) {
                    double expected = m->emission[3 * face + c] + m->reflectance[3 * face + c] * in[3 * corner + c];
                    CHECK(in[3 * corner + c] >= 0);
                    CHECK_NEAR(radiance[3 * corner + c], expected, 1e-6 * fmax(1.0, expected));
                    largest = fmax(largest, in[3 * corner + c]);
                }
            }
        }
        free(radiance);
        free(in);
    }
    CHECK(largest > 0.01); /* the room is lit: the check compared light, not zeros */
}

static void room_with_varied_faces(void)
{
    const double lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 2}, box_lo[3] = {-0.3, -0.3, 0}, box_hi[3] = {0.3, 0.3, 0.6};
    test_mesh meshes[2];
    memset(meshes, 0, sizeof meshes);
    test_mesh_add_box(&meshes[0], lo, hi, 4, 0.6f, 0.0f);
    test_mesh_add_solid_box(&meshes[1], box_lo, box_hi, 2, 0.4f, 0.0f);
    for (uint32_t f = 0; f < meshes[0].face_count; f++) {
        float *rho = meshes[0].reflectance + 3 * f;
        rho[0] = 0.2f + 0.7f * (float)(f % 5) / 4.0f; /* faces of one wall differ, as under a texture */
        rho[2] = 0.9f - 0.6f * (float)(f % 3) / 2.0f;
    }
    meshes[0].emission[3 * 90 + 0] = meshes[0].emission[3 * 90 + 1] = meshes[0].emission[3 * 90 + 2] = 5.0f;
    for (int ambient = 0; ambient < 2; ambient++) {
        animrad_scene *scene = test_scene_create(1);
        test_add_test_mesh(scene, &meshes[0], "room");
        test_add_test_mesh(scene, &meshes[1], "box");
        animrad_options options;
        animrad_options_init(&options);
        options.max_shots = 40; /* unconverged: with the ambient term, its share is in incoming too */
        options.ambient = (uint8_t)ambient;
        test_solve(scene, &options);
        check_radiance_from_incoming(scene, meshes, 2);
        float one[3];
        CHECK(animrad_get_corner_incoming(scene, 2, 0, one, 3) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(animrad_scene_last_error(scene), "mesh index 2") != NULL);
        CHECK(animrad_get_corner_incoming(scene, 0, 1, one, 3) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(animrad_get_corner_incoming(scene, 0, 0, one, 3) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(animrad_scene_last_error(scene), "'room'") != NULL);
        CHECK(animrad_get_corner_incoming(scene, 0, 0, NULL, 0) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        CHECK(animrad_get_corner_incoming(NULL, 0, 0, one, 3) == ANIMRAD_ERROR_INVALID_ARGUMENT);
        animrad_scene_destroy(scene);
    }
    test_mesh_free(&meshes[0]);
    test_mesh_free(&meshes[1]);
}

int main(void)
{
    lone_floor_under_a_sun();
    room_with_varied_faces();
    return test_finish("test_incoming");
}
