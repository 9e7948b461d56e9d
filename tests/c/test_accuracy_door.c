/* Accuracy case 11, equivalence on the door fixture (run by tests/blender/test_accuracy_door.py,
 * which exports blend_fixtures/door.blend to a scene file: test_accuracy_door SCENE.animrad).
 *   - Replay: frame f of a simultaneous solve of all frames (REPLAY_SHOTS shots) equals the
 *     one-frame scene of frame f (the door static there) shooting the same faces in the same order,
 *     to float rounding, for four frames spread over the animation.
 *   - Convergence: the simultaneous and the per-frame solve of two frames (first and last),
 *     each run to CONVERGED_TOLERANCE with patches of up to CONVERGED_PATCH_FACES faces (20,000
 *     single faces would need far more shots than a test can afford), agree within
 *     CONVERGED_RMS relative RMS in every frame. */
#include <math.h>
#include <string.h>

#include "test_util.h"

enum { REPLAY_SHOTS = 300, REPLAY_FRAMES = 4, CONVERGED_FRAMES = 2, CONVERGED_PATCH_FACES = 64 };
#define REPLAY_RELATIVE 1e-5
#define REPLAY_ABSOLUTE 1e-6
#define CONVERGED_TOLERANCE 0.1
#define CONVERGED_RMS 0.02

typedef struct difference {
    double relative_rms; /* sqrt(sum (a - b)^2 / sum b^2) over every corner value */
    double worst;        /* largest |a - b| / max(|a|, |b|) where max(|a|, |b|) > floor */
} difference;

static difference frame_difference(animrad_scene *a, uint32_t frame_a, animrad_scene *b, uint32_t frame_b,
                                   double floor)
{
    difference d = {0, 0};
    double squared = 0, reference = 0;
    for (uint32_t mesh = 0; mesh < animrad_scene_mesh_count(a); mesh++) {
        size_t count = 0;
        float *va = test_corner_radiance(a, mesh, frame_a, &count);
        float *vb = test_corner_radiance(b, mesh, frame_b, NULL);
        for (size_t k = 0; k < count; k++) {
            double delta = (double)va[k] - vb[k], scale = fmax(fabs(va[k]), fabs(vb[k]));
            squared += delta * delta;
            reference += (double)vb[k] * vb[k];
            if (scale > floor)
                d.worst = fmax(d.worst, fabs(delta) / scale);
        }
        free(va);
        free(vb);
    }
    d.relative_rms = reference > 0 ? sqrt(squared / reference) : sqrt(squared);
    return d;
}

/* Solves `animation` (every frame of the fixture) and replays its shots on one-frame slices. */
static void replay(animrad_scene *animation)
{
    uint32_t frame_count = animrad_scene_frame_count(animation);
    animrad_options options = test_replay_options();
    options.threads = 0;
    options.max_shots = REPLAY_SHOTS;
    test_solve_whole_faces(animation, &options);
    size_t length = 0;
    uint64_t *sequence = test_shooter_sequence(animation, UINT32_MAX, &length);
    CHECK(length == REPLAY_SHOTS);
    for (uint32_t k = 0; k < REPLAY_FRAMES; k++) {
        uint32_t frame = (uint32_t)((uint64_t)(frame_count - 1) * k / (REPLAY_FRAMES - 1));
        animrad_scene *single = test_scene_frames(animation, &frame, 1);
        test_solve_replay(single, sequence, length);
        difference d = frame_difference(animation, frame, single, 0, 1e-4);
        printf("door replay, frame %u of %u (%zu shots): relative RMS difference %.3g, worst %.3g\n", frame + 1,
               frame_count, length, d.relative_rms, d.worst);
        test_check_frames_match(animation, frame, single, 0, REPLAY_RELATIVE, REPLAY_ABSOLUTE);
        animrad_scene_destroy(single);
    }
    free(sequence);
}

static animrad_scene *solve_converged(const animrad_scene *source, const uint32_t *frames, animrad_mode mode)
{
    animrad_scene *scene = test_scene_frames(source, frames, CONVERGED_FRAMES);
    animrad_options options;
    animrad_options_init(&options);
    options.mode = mode;
    options.tolerance = CONVERGED_TOLERANCE;
    options.patch_faces = CONVERGED_PATCH_FACES;
    test_solve(scene, &options);
    animrad_stats stats = {.struct_size = sizeof stats};
    CHECK_OK(animrad_get_stats(scene, &stats));
    CHECK(stats.residual <= CONVERGED_TOLERANCE);
    printf("door, %s solve of %d frames: %llu shots, residual %.3g\n",
           mode == ANIMRAD_MODE_SIMULTANEOUS ? "simultaneous" : "per-frame", CONVERGED_FRAMES,
           (unsigned long long)stats.shots, stats.residual);
    return scene;
}

static void converged(const animrad_scene *source)
{
    uint32_t last = animrad_scene_frame_count(source) - 1;
    const uint32_t frames[CONVERGED_FRAMES] = {0, last}; /* the door shut and open */
    animrad_scene *simultaneous = solve_converged(source, frames, ANIMRAD_MODE_SIMULTANEOUS);
    animrad_scene *per_frame = solve_converged(source, frames, ANIMRAD_MODE_PER_FRAME);
    for (uint32_t k = 0; k < CONVERGED_FRAMES; k++) {
        difference d = frame_difference(simultaneous, k, per_frame, k, 1e-2);
        printf("door converged to %g, frame %u: simultaneous vs per-frame relative RMS difference %.3g "
               "(bar %g), worst %.3g\n", CONVERGED_TOLERANCE, frames[k] + 1, d.relative_rms, CONVERGED_RMS, d.worst);
        CHECK(d.relative_rms <= CONVERGED_RMS);
    }
    animrad_scene_destroy(simultaneous);
    animrad_scene_destroy(per_frame);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_accuracy_door SCENE.animrad (the door fixture exported by bake.py)\n");
        return 2;
    }
    char message[512];
    animrad_scene *source = NULL;
    animrad_result result = animrad_scene_read_file(argv[1], &source, message, sizeof message);
    if (result != ANIMRAD_OK) {
        fprintf(stderr, "%s: %s (%s)\n", argv[1], animrad_result_string(result), message);
        return 2;
    }
    CHECK(animrad_scene_frame_count(source) >= REPLAY_FRAMES);
    replay(source);
    converged(source);
    animrad_scene_destroy(source);
    return test_finish("test_accuracy_door");
}
