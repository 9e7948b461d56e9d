/* Meshes that cast no shadows (animrad_mesh_desc.casts_no_shadows: Blender's area lights, objects
 * with shadow visibility off). An emitter square (facing down) lights a receiver square (facing up)
 * one unit below; a blocker square between them, larger than both:
 * - casting no shadows and neither reflecting nor emitting, it changes nothing: the receiver reads
 *   bitwise what it reads without the blocker;
 * - casting no shadows and emitting (facing down, as an area light), it lights the receiver while the
 *   emitter's light still passes through it;
 * - casting shadows, the same blocker makes the receiver dark (so the first case can fail);
 * - the flag survives a scene file.
 * An emitter whose light nothing blocks (animrad_mesh_desc.shoots_unshadowed: a Blender area light
 * with Cast Shadow off) lights the receiver past the shadowing blocker bitwise as it does with no
 * blocker at all; the flag survives a scene file, whose solve gives bitwise the same.
 * Lights that cast no shadows (animrad_light_desc.casts_no_shadows: Blender's Cast Shadow off): a
 * floor under a sun, a black box between them. With the flag every floor corner takes the sun's
 * light as if the box were not there, exactly; without it the box's shadow is dark; the flag
 * survives a scene file, whose solve gives bitwise the same. */
#define _POSIX_C_SOURCE 200809L /* mkstemp */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

#define PI 3.14159265358979323846

#define EMISSION 1.0f
#define RECEIVER_REFLECTANCE 0.5f

typedef enum blocker { NO_BLOCKER, SHADOWLESS_BLOCKER, SHADOWING_BLOCKER, SHADOWLESS_EMITTER } blocker;

typedef struct scene_parts {
    test_mesh emitter, receiver, blocker;
} scene_parts;

/* The scene's bounds are the same with and without the blocker (it lies within the emitter's and
 * receiver's box), so ray origins are bitwise the same. */
static animrad_scene *build(scene_parts *parts, blocker kind, bool emitter_unshadowed)
{
    const double emitter_origin[3] = {-1, -1, 1}, emitter_u[3] = {0, 2, 0}, emitter_v[3] = {2, 0, 0};
    const double receiver_origin[3] = {-1, -1, 0}, receiver_u[3] = {2, 0, 0}, receiver_v[3] = {0, 2, 0};
    const double blocker_origin[3] = {-0.9, -0.9, 0.5}, blocker_u[3] = {0, 1.8, 0}, blocker_v[3] = {1.8, 0, 0};
    memset(parts, 0, sizeof *parts);
    test_mesh_add_grid(&parts->emitter, emitter_origin, emitter_u, emitter_v, 2, 0.0f, EMISSION);
    test_mesh_add_grid(&parts->receiver, receiver_origin, receiver_u, receiver_v, 4, RECEIVER_REFLECTANCE, 0.0f);
    animrad_scene *scene = test_scene_create(1);
    animrad_mesh_desc emitter = test_mesh_desc(&parts->emitter, "emitter");
    emitter.shoots_unshadowed = emitter_unshadowed ? 3 : 0; /* any nonzero value: normalised to 1 */
    test_add_mesh(scene, &emitter);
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

/* The scene written to a scene file and read back (NULL, counted as a failure, when either fails). */
static animrad_scene *round_trip(animrad_scene *scene)
{
    char path[] = "/tmp/animrad_shadowless_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0)
        return NULL;
    close(fd);
    animrad_scene *read = NULL;
    CHECK_OK(animrad_scene_write_file(scene, path));
    CHECK_OK(animrad_scene_read_file(path, &read, NULL, 0));
    unlink(path);
    return read;
}

/* The floor (mesh 0) and the black box (mesh 1) under a sun that casts shadows or not. */
static animrad_scene *sun_scene(test_mesh *floor, test_mesh *box, uint8_t casts_no_shadows)
{
    static const float direction[3] = {0.3f, 0.0f, -1.0f}, intensity[3] = {1.5f, 1.0f, 0.5f};
    const double origin[3] = {-2, -2, 0}, u[3] = {4, 0, 0}, v[3] = {0, 4, 0}, lo[3] = {-0.5, -0.5, 0.5},
                 hi[3] = {0.5, 0.5, 1.0};
    memset(floor, 0, sizeof *floor);
    memset(box, 0, sizeof *box);
    test_mesh_add_grid(floor, origin, u, v, 8, 0.5f, 0.0f);
    test_mesh_add_solid_box(box, lo, hi, 1, 0.0f, 0.0f); /* reflects nothing: only its shadow could show */
    animrad_scene *scene = test_scene_create(1);
    test_add_test_mesh(scene, floor, "floor");
    test_add_test_mesh(scene, box, "box");
    animrad_light_desc sun = {.name = "sun", .type = ANIMRAD_LIGHT_SUN, .direction = direction,
                              .intensity = intensity, .casts_no_shadows = casts_no_shadows};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    return scene;
}

static void check_light_without_shadows(void)
{
    test_mesh floor, box, floor2, box2;
    animrad_scene *through = sun_scene(&floor, &box, 7); /* any nonzero value: normalised to 1 */
    animrad_scene *shadowed = sun_scene(&floor2, &box2, 0);
    test_solve(through, NULL);
    test_solve(shadowed, NULL);
    double cosine = 1.0 / sqrt(0.3 * 0.3 + 1.0), expected[3] = {1.5 * cosine / PI, 1.0 * cosine / PI, 0.5 * cosine / PI};
    size_t n = (size_t)floor.corner_count * 3;
    float *in = malloc(n * sizeof *in), *dark = malloc(n * sizeof *dark);
    CHECK(in && dark);
    if (in && dark) {
        CHECK_OK(animrad_get_corner_incoming(through, 0, 0, in, n));
        CHECK_OK(animrad_get_corner_incoming(shadowed, 0, 0, dark, n));
        double darkest = 1;
        for (size_t k = 0; k < n; k++) {
            CHECK_NEAR(in[k], expected[k % 3], 1e-6);
            darkest = fmin(darkest, dark[k] / expected[k % 3]);
        }
        CHECK(darkest < 0.01); /* the box's shadow: so the first check can fail */
    }
    animrad_scene *read = round_trip(through);
    animrad_light_desc desc;
    if (read) {
        CHECK_OK(animrad_scene_get_light(read, 0, &desc));
        CHECK(desc.casts_no_shadows == 1);
        test_solve(read, NULL);
        test_check_frames_match(read, 0, through, 0, 0, 0);
    }
    animrad_scene_destroy(read);
    free(in);
    free(dark);
    animrad_scene_destroy(through);
    animrad_scene_destroy(shadowed);
    test_mesh_free(&floor);
    test_mesh_free(&box);
    test_mesh_free(&floor2);
    test_mesh_free(&box2);
}

int main(void)
{
    check_light_without_shadows();
    animrad_options options;
    animrad_options_init(&options);
    options.tolerance = 1e-6;
    scene_parts open_parts, shadowless_parts, shadowing_parts, emitting_parts, unshadowed_parts;
    animrad_scene *open = build(&open_parts, NO_BLOCKER, false);
    animrad_scene *shadowless = build(&shadowless_parts, SHADOWLESS_BLOCKER, false);
    animrad_scene *shadowing = build(&shadowing_parts, SHADOWING_BLOCKER, false);
    animrad_scene *emitting = build(&emitting_parts, SHADOWLESS_EMITTER, false);
    animrad_scene *unshadowed = build(&unshadowed_parts, SHADOWING_BLOCKER, true);
    test_solve(open, &options);
    test_solve(shadowless, &options);
    test_solve(shadowing, &options);
    test_solve(emitting, &options);
    test_solve(unshadowed, &options);

    size_t count = 0;
    float *lit = test_corner_radiance(open, 1, 0, &count);
    float *through = test_corner_radiance(shadowless, 1, 0, NULL);
    float *shadowed = test_corner_radiance(shadowing, 1, 0, NULL);
    float *doubled = test_corner_radiance(emitting, 1, 0, NULL);
    float *past = test_corner_radiance(unshadowed, 1, 0, NULL);
    CHECK(lit && through && shadowed && doubled && past && count > 0);
    if (lit && through && shadowed && doubled && past) {
        CHECK(memcmp(lit, through, count * sizeof *lit) == 0);
        CHECK(memcmp(lit, past, count * sizeof *lit) == 0);
        double lit_mean = mean(lit, count);
        CHECK(lit_mean > 0.05);
        CHECK(mean(shadowed, count) < 0.2 * lit_mean); /* the blocker covers most of the emitter */
        /* The blocker's own light adds to the emitter's, which still passes through it. */
        CHECK(mean(doubled, count) > 1.5 * lit_mean);
    }
    /* The flag round-trips through a scene file. */
    animrad_scene *read = round_trip(shadowless);
    animrad_mesh_desc desc;
    if (read) {
        CHECK_OK(animrad_scene_get_mesh(read, 2, &desc));
        CHECK(desc.casts_no_shadows == 1);
        CHECK_OK(animrad_scene_get_mesh(read, 1, &desc));
        CHECK(desc.casts_no_shadows == 0);
        CHECK(desc.shoots_unshadowed == 0);
    }
    animrad_scene_destroy(read);
    read = round_trip(unshadowed);
    if (read) {
        CHECK_OK(animrad_scene_get_mesh(read, 0, &desc));
        CHECK(desc.shoots_unshadowed == 1);
        test_solve(read, &options);
        test_check_frames_match(read, 0, unshadowed, 0, 0, 0);
    }
    animrad_scene_destroy(read);

    free(lit);
    free(through);
    free(shadowed);
    free(doubled);
    free(past);
    animrad_scene *scenes[] = {open, shadowless, shadowing, emitting, unshadowed};
    for (size_t k = 0; k < 5; k++)
        animrad_scene_destroy(scenes[k]);
    free_parts(&open_parts);
    free_parts(&shadowless_parts);
    free_parts(&shadowing_parts);
    free_parts(&emitting_parts);
    free_parts(&unshadowed_parts);
    return test_finish("test_shadowless");
}
