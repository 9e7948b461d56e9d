#include "fuzz_util.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

uint8_t fuzz_u8(fuzz_bytes *in)
{
    return in->offset < in->size ? in->data[in->offset++] : 0;
}

uint32_t fuzz_u32(fuzz_bytes *in)
{
    uint32_t value = 0;
    for (int i = 0; i < 4; i++)
        value |= (uint32_t)fuzz_u8(in) << (8 * i);
    return value;
}

uint32_t fuzz_below(fuzz_bytes *in, uint32_t bound)
{
    uint32_t raw = bound <= 256 ? fuzz_u8(in) : fuzz_u32(in);
    return raw % bound;
}

float fuzz_float(fuzz_bytes *in, float range, int allow_hostile, int *hostile)
{
    uint8_t kind = allow_hostile ? fuzz_u8(in) : 0;
    if (kind < 224) /* ordinary: a grid value, so triangles are often well shaped */
        return range * ((float)fuzz_u8(in) / 127.5f - 1.0f);
    static const float special[] = {NAN, INFINITY, -INFINITY, 3.0e38f, -3.0e38f, 1e20f, 1e-45f, -1e-45f,
                                    1e-38f, 0.0f, -0.0f, 1.0f, 0.999f, 1e-30f};
    uint32_t which = kind - 224u;
    float value;
    if (which < sizeof special / sizeof special[0]) {
        value = special[which];
    } else {
        uint32_t bits = fuzz_u32(in);
        memcpy(&value, &bits, sizeof value);
    }
    *hostile = 1;
    return value;
}

void fuzz_require(int cond, const char *format, ...)
{
    if (cond)
        return;
    va_list args;
    va_start(args, format);
    fputs("contract broken: ", stderr);
    vfprintf(stderr, format, args);
    fputc('\n', stderr);
    va_end(args);
    abort();
}

int fuzz_documented(animrad_result result)
{
    return result >= ANIMRAD_OK && result <= ANIMRAD_ERROR_FORMAT;
}

void fuzz_check_message(const animrad_scene *scene, animrad_result result, const char *call)
{
    const char *message = animrad_scene_last_error(scene);
    fuzz_require(fuzz_documented(result), "%s returned undocumented code %d", call, (int)result);
    fuzz_require(message != NULL, "%s: last_error is NULL", call);
    fuzz_require((result == ANIMRAD_OK) == (message[0] == '\0'), "%s returned %s with message '%s'", call,
                 animrad_result_string(result), message);
}

static int moderate(const float *values, size_t count)
{
    for (size_t i = 0; values && i < count; i++) {
        float a = fabsf(values[i]);
        if (a != 0 && (a < 1e-4f || a > 1e4f))
            return 0;
    }
    return 1;
}

static int scene_is_moderate(const animrad_scene *scene)
{
    uint32_t frames = animrad_scene_frame_count(scene);
    for (uint32_t i = 0; i < animrad_scene_mesh_count(scene); i++) {
        animrad_mesh_desc m;
        fuzz_require(animrad_scene_get_mesh(scene, i, &m) == ANIMRAD_OK, "get_mesh(%u) failed", i);
        size_t position_frames = m.positions_per_frame ? frames : 1;
        if (!moderate(m.positions, 3 * (size_t)m.vertex_count * position_frames) ||
            !moderate(m.corner_normals, 3 * (size_t)m.corner_count * position_frames) ||
            !moderate(m.emission, 3 * (size_t)m.face_count * (m.emission_per_frame ? frames : 1)))
            return 0;
    }
    for (uint32_t i = 0; i < animrad_scene_light_count(scene); i++) {
        animrad_light_desc l;
        fuzz_require(animrad_scene_get_light(scene, i, &l) == ANIMRAD_OK, "get_light(%u) failed", i);
        size_t transforms = l.transform_per_frame ? frames : 1;
        if (!moderate(l.position, 3 * transforms) || !moderate(l.intensity, 3 * (l.intensity_per_frame ? frames : 1)))
            return 0;
    }
    return 1;
}

/* Every query that must be refused after a solve with results: codes and messages. */
static void check_bad_queries(animrad_scene *scene, uint32_t corner_count)
{
    uint32_t frames = animrad_scene_frame_count(scene), meshes = animrad_scene_mesh_count(scene);
    float one[3];
    animrad_result r = animrad_get_corner_radiance(scene, meshes, 0, one, 3);
    fuzz_require(r == ANIMRAD_ERROR_INVALID_ARGUMENT, "mesh out of range gave %s", animrad_result_string(r));
    fuzz_check_message(scene, r, "get_corner_radiance(bad mesh)");
    r = animrad_get_corner_radiance(scene, 0, frames, one, 3);
    fuzz_require(r == ANIMRAD_ERROR_INVALID_ARGUMENT, "frame out of range gave %s", animrad_result_string(r));
    r = animrad_get_corner_radiance(scene, 0, 0, one, 3 * (size_t)corner_count - 1);
    fuzz_require(r == ANIMRAD_ERROR_INVALID_ARGUMENT, "short output gave %s", animrad_result_string(r));
    fuzz_check_message(scene, r, "get_corner_radiance(short)");
    r = animrad_get_corner_incoming(scene, meshes, 0, one, 3);
    fuzz_require(r == ANIMRAD_ERROR_INVALID_ARGUMENT, "incoming: mesh out of range gave %s", animrad_result_string(r));
    fuzz_check_message(scene, r, "get_corner_incoming(bad mesh)");
}

animrad_result fuzz_solve_and_read(animrad_scene *scene, const animrad_options *options,
                                   const animrad_experimental_options *experimental)
{
    uint32_t frames = animrad_scene_frame_count(scene), meshes = animrad_scene_mesh_count(scene);
    int check_nan = scene_is_moderate(scene);
    animrad_result solved = animrad_solve_experimental(scene, options, experimental);
    fuzz_check_message(scene, solved, "animrad_solve");
    if (solved != ANIMRAD_OK && solved != ANIMRAD_ERROR_CANCELLED) {
        float one[3];
        animrad_result r = animrad_get_corner_radiance(scene, 0, 0, one, 3);
        fuzz_require(r == ANIMRAD_ERROR_STATE, "results after a failed solve gave %s", animrad_result_string(r));
        return solved;
    }
    animrad_stats stats = {.struct_size = sizeof stats};
    fuzz_require(animrad_get_stats(scene, &stats) == ANIMRAD_OK, "get_stats failed after a solve");
    fuzz_require(stats.frames == frames && (stats.cancelled != 0) == (solved == ANIMRAD_ERROR_CANCELLED),
                 "stats: %u frames, cancelled %u", stats.frames, stats.cancelled);
    fuzz_require(!check_nan || !isnan(stats.residual), "residual is NaN");
    if (options && options->max_shots && !(experimental && experimental->shooter_sequence_length)) {
        uint64_t limit = options->max_shots * (options->mode == ANIMRAD_MODE_PER_FRAME ? frames : 1u);
        fuzz_require(stats.shots <= limit, "%llu shots, at most %llu allowed", (unsigned long long)stats.shots,
                     (unsigned long long)limit);
    }
    size_t history_count = 0;
    fuzz_require(animrad_get_history(scene, NULL, 0, &history_count) == ANIMRAD_OK, "get_history failed");
    fuzz_require(history_count == stats.shots, "history has %zu records for %llu shots", history_count,
                 (unsigned long long)stats.shots);

    uint32_t largest_corner_count = 1;
    for (uint32_t i = 0; i < meshes; i++) {
        animrad_mesh_desc m;
        animrad_scene_get_mesh(scene, i, &m);
        if (m.corner_count > largest_corner_count)
            largest_corner_count = m.corner_count;
    }
    float *rgb = malloc(3 * (size_t)largest_corner_count * sizeof *rgb);
    fuzz_require(rgb != NULL, "out of memory in the fuzzer");
    for (uint32_t i = 0; i < meshes; i++) {
        animrad_mesh_desc m;
        animrad_scene_get_mesh(scene, i, &m);
        for (uint32_t f = 0; f < frames; f++) {
            animrad_result r = animrad_get_corner_radiance(scene, i, f, rgb, 3 * (size_t)m.corner_count);
            fuzz_check_message(scene, r, "get_corner_radiance");
            fuzz_require(r == ANIMRAD_OK, "get_corner_radiance(%u, %u) gave %s", i, f, animrad_result_string(r));
            for (size_t k = 0; check_nan && k < 3 * (size_t)m.corner_count; k++)
                fuzz_require(!isnan(rgb[k]), "mesh %u frame %u value %zu is NaN (moderate scene)", i, f, k);
            r = animrad_get_corner_incoming(scene, i, f, rgb, 3 * (size_t)m.corner_count);
            fuzz_require(r == ANIMRAD_OK, "get_corner_incoming(%u, %u) gave %s", i, f, animrad_result_string(r));
            for (size_t k = 0; check_nan && k < 3 * (size_t)m.corner_count; k++)
                fuzz_require(!isnan(rgb[k]), "mesh %u frame %u incoming %zu is NaN (moderate scene)", i, f, k);
        }
    }
    animrad_mesh_desc first;
    animrad_scene_get_mesh(scene, 0, &first);
    check_bad_queries(scene, first.corner_count);
    free(rgb);
    return solved;
}
