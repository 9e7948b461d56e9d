/* Writes the fuzzers' seed corpus: scene files of the C tests' fixtures (written through the public
 * API, so they are valid) into DIR/scene_file, and a few byte strings for the API fuzzer into
 * DIR/api. DIR/scene_file/room_moving.animrad is also the scene tests/reliability.sh solves under
 * valgrind. Usage: make_corpus DIR (both subfolders must exist). */
#include <stdio.h>
#include <string.h>

#include "animrad.h"
#include "test_util.h"

static int write_scene(animrad_scene *scene, const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/scene_file/%s.animrad", dir, name);
    animrad_result result = animrad_scene_write_file(scene, path);
    if (result != ANIMRAD_OK)
        fprintf(stderr, "make_corpus: %s: %s\n", path, animrad_scene_last_error(scene));
    animrad_scene_destroy(scene);
    return result == ANIMRAD_OK ? 0 : 1;
}

/* A lit box of 70 frames (frame masks of two words) with a blinking, per-frame-emitting panel and
 * one light of each kind, animated. */
static animrad_scene *lights_scene(void)
{
    enum { FRAMES = 70 };
    const double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
    const double origin[3] = {0.5, 0.5, 1.0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    test_mesh box = {0}, panel = {0};
    test_mesh_add_box(&box, lo, hi, 2, 0.5f, 0.0f);
    test_mesh_add_grid(&panel, origin, u, v, 1, 0.3f, 0.0f);
    animrad_scene *scene = test_scene_create(FRAMES);
    animrad_mesh_desc desc = test_mesh_desc(&box, "box");
    test_add_mesh(scene, &desc);

    uint8_t presence[FRAMES];
    float emission[FRAMES * 3], position[FRAMES * 3], direction[FRAMES * 3], intensity[FRAMES * 3];
    for (uint32_t f = 0; f < FRAMES; f++) {
        presence[f] = f % 3 != 0;
        for (int a = 0; a < 3; a++) {
            emission[3 * f + a] = (float)(f % 5);
            position[3 * f + a] = a == 2 ? 1.8f : 0.5f + 0.01f * (float)f;
            direction[3 * f + a] = a == 2 ? -1.0f : 0.1f;
            intensity[3 * f + a] = (float)(f % 7);
        }
    }
    desc = test_mesh_desc(&panel, "panel");
    desc.emission = emission;
    desc.emission_per_frame = 1;
    desc.presence = presence;
    test_add_mesh(scene, &desc);

    for (int type = ANIMRAD_LIGHT_POINT; type <= ANIMRAD_LIGHT_SUN; type++) {
        animrad_light_desc light;
        memset(&light, 0, sizeof light);
        light.type = (animrad_light_type)type;
        light.position = position;
        light.direction = direction;
        light.transform_per_frame = 1;
        light.intensity = intensity;
        light.intensity_per_frame = type != ANIMRAD_LIGHT_SUN;
        light.spot_angle = 1.0f;
        light.spot_blend = 0.2f;
        if (animrad_scene_add_light(scene, &light, NULL) != ANIMRAD_OK) {
            fprintf(stderr, "make_corpus: add_light: %s\n", animrad_scene_last_error(scene));
            test_failures++;
        }
    }
    test_mesh_free(&box);
    test_mesh_free(&panel);
    return scene;
}

static int write_bytes(const char *dir, const char *name, const void *bytes, size_t size)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/api/%s", dir, name);
    FILE *file = fopen(path, "wb");
    int failed = !file || fwrite(bytes, 1, size, file) != size;
    if (file)
        failed |= fclose(file) != 0;
    if (failed)
        fprintf(stderr, "make_corpus: cannot write %s\n", path);
    return failed;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_corpus DIR\n");
        return 2;
    }
    const char *dir = argv[1];
    int failed = 0;
    failed |= write_scene(test_room_scene(2, 1, TEST_OBJECT_STATIC, 0), dir, "room_static");
    failed |= write_scene(test_room_scene(2, 3, TEST_OBJECT_MOVING, 0), dir, "room_moving");
    failed |= write_scene(test_room_scene(1, 65, TEST_OBJECT_STILL, 2), dir, "room_still_65");
    failed |= write_scene(lights_scene(), dir, "lights_70");

    /* API seeds: empty (1 frame, 1 empty mesh), a typical small scene, and every byte value. */
    uint8_t seed[512];
    failed |= write_bytes(dir, "empty", seed, 0);
    for (size_t i = 0; i < sizeof seed; i++)
        seed[i] = (uint8_t)(i * 37u + 11u);
    failed |= write_bytes(dir, "pattern", seed, sizeof seed);
    for (size_t i = 0; i < 256; i++)
        seed[i] = (uint8_t)i;
    failed |= write_bytes(dir, "ramp", seed, 256);
    return failed || test_failures ? 1 : 0;
}
