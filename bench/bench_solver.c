/* Solver throughput on a synthetic room (tests/c/test_util.c's comparison scene): prints one JSON
 * line with the counts and timings of a solve. Usage:
 *   bench_solver [--wall N] [--frames M] [--shots S] [--threads T] [--mode simultaneous|per-frame]
 * Timings belong here, never in tests. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

int main(int argc, char **argv)
{
    uint32_t wall = 40, frames = 1, threads = 0;
    uint64_t shots = 200;
    animrad_mode mode = ANIMRAD_MODE_SIMULTANEOUS;
    for (int i = 1; i + 1 < argc; i += 2) {
        unsigned long long value = strtoull(argv[i + 1], NULL, 10);
        if (!strcmp(argv[i], "--wall"))
            wall = (uint32_t)value;
        else if (!strcmp(argv[i], "--frames"))
            frames = (uint32_t)value;
        else if (!strcmp(argv[i], "--shots"))
            shots = value;
        else if (!strcmp(argv[i], "--threads"))
            threads = (uint32_t)value;
        else if (!strcmp(argv[i], "--mode"))
            mode = !strcmp(argv[i + 1], "per-frame") ? ANIMRAD_MODE_PER_FRAME : ANIMRAD_MODE_SIMULTANEOUS;
        else {
            fprintf(stderr, "bench_solver: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    animrad_scene *scene = test_room_scene(wall, frames, frames > 1 ? TEST_OBJECT_MOVING : TEST_OBJECT_STATIC, 0);
    if (!scene)
        return 1;
    uint32_t triangles = 0;
    for (uint32_t m = 0; m < animrad_scene_mesh_count(scene); m++) {
        animrad_mesh_desc desc;
        animrad_scene_get_mesh(scene, m, &desc);
        triangles += desc.triangle_count;
    }
    animrad_options options = {.mode = mode, .max_shots = shots, .threads = threads};
    animrad_result result = animrad_solve(scene, &options);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "bench_solver: %s\n", animrad_scene_last_error(scene));
        return 1;
    }
    animrad_stats st;
    animrad_get_stats(scene, &st);
    printf("{\"triangles\": %u, \"frames\": %u, \"threads\": %u, \"shots\": %llu, \"rays\": %llu, "
           "\"dynamic_rays\": %llu, \"filter_calls\": %llu, \"form_factors\": %llu, \"seconds_build\": %.4f, "
           "\"seconds_form_factors\": %.4f, \"seconds_visibility\": %.4f, \"seconds_bookkeeping\": %.4f, "
           "\"seconds_total\": %.4f, \"rays_per_second\": %.0f, \"residual\": %.6g}\n",
           triangles, st.frames, st.threads, (unsigned long long)st.shots, (unsigned long long)st.rays,
           (unsigned long long)st.dynamic_rays, (unsigned long long)st.filter_calls,
           (unsigned long long)st.form_factors, st.seconds_build, st.seconds_form_factors, st.seconds_visibility,
           st.seconds_bookkeeping, st.seconds_total, (double)st.rays / st.seconds_visibility, st.residual);
    animrad_scene_destroy(scene);
    return 0;
}
