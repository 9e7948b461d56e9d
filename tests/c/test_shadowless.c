/* Meshes that cast no shadows (animrad_mesh_desc.casts_no_shadows: Blender's area lights, objects
 * with shadow visibility off). An emitter square (facing down) lights a receiver square (facing up)
 * one unit below; a blocker square between them, larger than both:
 * - casting no shadows and neither reflecting nor emitting, it changes nothing: the receiver reads
 *   bitwise what it reads without the blocker;
 * - casting no shadows and emitting (facing down, as an area light), it lights the receiver while the
 *   emitter's light still passes through it;
 * - casting shadows, the same blocker makes the receiver dark (so the first case can fail);
 * - the flag survives a scene file. */
#define _POSIX_C_SOURCE 200809L /* mkstemp */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

#define EMISSION 1.0f
#define RECEIVER_REFLECTANCE 0.5f

typedef enum blocker { NO_BLOCKER, SHADOWLESS_BLOCKER, SHADOWING_BLOCKER, SHADOWLESS_EMITTER } blocker;

typedef struct scene_parts {
    test_mesh emitter, receiver, blocker;
} scene_parts;

/* The scene's bounds are the same with and without the blocker (it lies within the emitter's and
 * receiver's box), so ray origins are bitwise the same. */
static animrad_scene *build(scene_parts *parts, blocker kind)
{
    const double emitter_origin[3] = {-1, -1, 1}, emitter_u[3] = {0, 2, 0}, emitter_v[3] = {2, 0, 0};
    const double receiver_origin[3] = {-1, -1, 0}, receiver_u[3] = {2, 0, 0}, receiver_v[3] = {0, 2, 0};
    const double blocker_origin[3] = {-0.9, -0.9, 0.5}, blocker_u[3] = {0, 1.8, 0}, blocker_v[3] = {1.8, 0, 0};
    memset(parts, 0, sizeof *parts);
    test_mesh_add_grid(&parts->emitter, emitter_origin, emitter_u, emitter_v, 2, 0.0f, EMISSION);
    test_mesh_add_grid(&parts->receiver, receiver_origin, receiver_u, receiver_v, 4, RECEIVER_REFLECTANCE, 0.0f);
    animrad_scene *scene = test_scene_create(1);
    test_add_test_mesh(scene, &parts->emitter, "emitter");
    test_add_test_mesh(scene, &parts->receiver, "receiver");
    if (kind != NO_BLOCKER) {
        /* Facing down, towards the receiver. */
        float emission = kind == SHADOWLESS_EMITTER ? EMISSION : 0.0f;
        test_mesh_add_grid(&parts->blocker, blocker_origin, blocker_u, blocker_v, 2, 0.0f, emission);
        animrad_mesh_desc desc = test_mesh_desc(&parts->blocker, "blocker");
        desc.casts_no_shadows = kind != SHADOWING_BLOCKER;
        test_add_mesh(scene, &desc);
    }
    return scene;
}

static void free_parts(scene_parts *parts)
{
    test_mesh_free(&parts->emitter);
    test_mesh_free(&parts->receiver);
    test_mesh_free(&parts->blocker);
}

static double mean(const float *values, size_t count)
{
    double sum = 0;
    for (size_t k = 0; k < count; k++)
        sum += values[k];
    return count ? sum / (double)count : 0;
}

int main(void)
{
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-6;
    scene_parts open_parts, shadowless_parts, shadowing_parts, emitting_parts;
    animrad_scene *open = build(&open_parts, NO_BLOCKER);
    animrad_scene *shadowless = build(&shadowless_parts, SHADOWLESS_BLOCKER);
    animrad_scene *shadowing = build(&shadowing_parts, SHADOWING_BLOCKER);
    animrad_scene *emitting = build(&emitting_parts, SHADOWLESS_EMITTER);
    test_solve(open, &options);
    test_solve(shadowless, &options);
    test_solve(shadowing, &options);
    test_solve(emitting, &options);

    size_t count = 0;
    float *lit = test_corner_radiance(open, 1, 0, &count);
    float *through = test_corner_radiance(shadowless, 1, 0, NULL);
    float *shadowed = test_corner_radiance(shadowing, 1, 0, NULL);
    float *doubled = test_corner_radiance(emitting, 1, 0, NULL);
    CHECK(lit && through && shadowed && doubled && count > 0);
    if (lit && through && shadowed && doubled) {
        CHECK(memcmp(lit, through, count * sizeof *lit) == 0);
        double lit_mean = mean(lit, count);
        CHECK(lit_mean > 0.05);
        CHECK(mean(shadowed, count) < 0.2 * lit_mean); /* the blocker covers most of the emitter */
        /* The blocker's own light adds to the emitter's, which still passes through it. */
        CHECK(mean(doubled, count) > 1.5 * lit_mean);
    }
    /* The flag round-trips through a scene file. */
    char path[] = "/tmp/animrad_shadowless_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0) {
        close(fd);
        CHECK_OK(animrad_scene_write_file(shadowless, path));
        animrad_scene *read = NULL;
        CHECK_OK(animrad_scene_read_file(path, &read, NULL, 0));
        animrad_mesh_desc desc;
        if (read) {
            CHECK_OK(animrad_scene_get_mesh(read, 2, &desc));
            CHECK(desc.casts_no_shadows == 1);
            CHECK_OK(animrad_scene_get_mesh(read, 1, &desc));
            CHECK(desc.casts_no_shadows == 0);
        }
        animrad_scene_destroy(read);
        unlink(path);
    }

    free(lit);
    free(through);
    free(shadowed);
    free(doubled);
    animrad_scene *scenes[] = {open, shadowless, shadowing, emitting};
    for (size_t k = 0; k < 4; k++)
        animrad_scene_destroy(scenes[k]);
    free_parts(&open_parts);
    free_parts(&shadowless_parts);
    free_parts(&shadowing_parts);
    free_parts(&emitting_parts);
    return test_finish("test_shadowless");
}
