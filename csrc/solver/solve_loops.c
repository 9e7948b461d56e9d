/*
 * The solve loops (docs/ALGORITHM.md §5): simultaneous progressive refinement picks, in every
 * step, the patch whose unshot power is largest in any frame (the paper's eq. 1) and shoots it in
 * every frame where it has unshot power, so every frame sees the same shooter sequence; the
 * per-frame baseline solves each frame on its own with its own order. After every shot: the
 * components, the history and the progress callback.
 */
#include <math.h>
#include <stdlib.h>

#include "solver.h"
#include "util.h"

double largest_relative_residual(const solver *s)
{
    double largest = 0;
    for (uint32_t f = 0; f < s->topology.frames; f++)
        largest = fmax(largest, s->state.relative[f]);
    return largest;
}

static double total_residual(const solver *s)
{
    double total = 0;
    for (uint32_t f = 0; f < s->topology.frames; f++)
        total += s->state.residual[f];
    return total;
}

static bool record_shot(animrad_scene *scene, animrad_shot_record record)
{
    if (scene->history_count == scene->history_capacity) {
        size_t capacity = scene->history_capacity ? 2 * scene->history_capacity : 1024;
        animrad_shot_record *grown = realloc(scene->history, capacity * sizeof *grown);
        if (!grown)
            return false;
        scene->history = grown;
        scene->history_capacity = capacity;
    }
    scene->history[scene->history_count++] = record;
    return true;
}

/* A patch is named by its first face (the one it grew from). */
static uint64_t patch_face_id(const solver *s, uint32_t patch)
{
    const face_ref *seed = &s->topology.faces[s->patches.faces[s->patches.patches[patch].first_face]];
    return animrad_face_id(seed->mesh, seed->local);
}

/* After a shot: history, stats and the progress callback. Returns a code other than OK to stop. */
static animrad_result after_shot(solve_run *run, uint32_t patch, uint32_t frame, double progress_shots)
{
    animrad_scene *scene = run->scene;
    solver *s = run->s;
    const solve_settings *o = &run->settings;
    scene->stats.shots++;
    components_update(&s->components, &s->topology, &s->state);
    double largest = largest_relative_residual(s);
    double relative = frame == UINT32_MAX ? largest : s->state.relative[frame];
    animrad_shot_record record = {.shooter = patch_face_id(s, patch), .frame = frame,
                                  .seconds = animrad_now_seconds() - run->start, .residual = total_residual(s),
                                  .relative = largest};
    if (!record_shot(scene, record)) {
        animrad_set_error(scene, "out of memory for the shot history");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    bool cancel = false;
    if (o->progress) {
        double fraction = progress_shots;
        if (o->tolerance > 0 && relative > 0)
            fraction = fmax(fraction, log(relative) / log(o->tolerance));
        fraction = fmin(1.0, fmax(0.0, fraction));
        cancel = o->progress(o->progress_user_data, fraction, scene->stats.shots, largest) != 0;
    }
    if (work_share_any(&s->share, cancel)) {
        animrad_set_error(scene, "cancelled after %llu shots", (unsigned long long)scene->stats.shots);
        return ANIMRAD_ERROR_CANCELLED;
    }
    return ANIMRAD_OK;
}

/* Shoots exactly the patches of the settings' face sequence, in order, into every frame. */
static animrad_result replay(solve_run *run, const uint32_t *all)
{
    solver *s = run->s;
    const solve_settings *o = &run->settings;
    animrad_result result = ANIMRAD_OK;
    for (uint64_t i = 0; i < o->sequence_length && result == ANIMRAD_OK; i++) {
        uint32_t mesh_index = (uint32_t)(o->sequence[i] >> 32);
        uint32_t patch = s->patches.face_patch[s->topology.meshes[mesh_index].first_face + (uint32_t)o->sequence[i]];
        shoot_patch(run, patch, all, s->topology.frames);
        result = after_shot(run, patch, UINT32_MAX, (double)(i + 1) / (double)o->sequence_length);
    }
    return result;
}

/* Whether every frame (frame UINT32_MAX), or the one, has its components within the tolerance. */
static bool parts_converged(const solver *s, const solve_settings *o, uint32_t frame)
{
    if (!(o->tolerance > 0))
        return false;
    for (uint32_t f = frame == UINT32_MAX ? 0 : frame; f < (frame == UINT32_MAX ? s->topology.frames : frame + 1); f++)
        if (s->state.part_relative[f] > o->tolerance)
            return false;
    return true;
}

/* A patch's largest unshot power against its mesh's reference (§11), over the frames (or the one)
 * where its mesh is not yet within the tolerance of its own light. */
static double own_light_priority(const solver *s, double tolerance, uint32_t patch, uint32_t frame)
{
    const topology *t = &s->topology;
    const components *c = &s->components;
    uint32_t mesh_index = s->patches.patches[patch].mesh;
    double largest = 0;
    for (uint32_t f = frame == UINT32_MAX ? 0 : frame; f < (frame == UINT32_MAX ? t->frames : frame + 1); f++) {
        size_t at = (size_t)mesh_index * t->frames + f;
        double reference = c->mesh_reference[at];
        if (reference > 0 && c->mesh_unshot[PARTIAL_SUMS * at] > tolerance * reference)
            largest = fmax(largest, s->state.patch_power[patch_row(&s->share, patch) * t->frames + f] / reference);
    }
    return largest;
}

/* The paper's eq. 1: the patch with the largest unshot power in any frame (frame UINT32_MAX) or
 * in one frame (the per-frame solve), weighed by its component's light while parts of the scene
 * are still independent; ties to the first. Once every component is within the tolerance, the
 * meshes not yet within it of their own light are shot, largest unshot power against that light
 * first (§11). UINT32_MAX when nothing is left to shoot. Each process scans its own patches, then
 * the processes' best are compared (§13a). */
static uint32_t next_shooter(solve_run *run, uint32_t frame)
{
    solver *s = run->s;
    const topology *t = &s->topology;
    uint32_t best = UINT32_MAX;
    double best_power = 0;
    bool own_light = parts_converged(s, &run->settings, frame);
    for (uint32_t patch = s->share.patch_first; patch < s->share.patch_end; patch++) {
        double power;
        if (own_light) {
            power = own_light_priority(s, run->settings.tolerance, patch, frame);
        } else {
            power = frame == UINT32_MAX ? s->state.max_power[patch]
                                        : s->state.patch_power[patch_row(&s->share, patch) * t->frames + frame];
            power *= s->components.weight[s->patches.patches[patch].mesh];
        }
        if (power > best_power) {
            best_power = power;
            best = patch;
        }
    }
    work_share_best_shooter(&s->share, &best, &best_power);
    return best;
}

animrad_result solve_simultaneous(solve_run *run)
{
    solver *s = run->s;
    uint32_t *all = malloc((size_t)s->topology.frames * sizeof *all);
    if (!all) {
        animrad_set_error(run->scene, "out of memory");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    for (uint32_t f = 0; f < s->topology.frames; f++)
        all[f] = f;
    const solve_settings *o = &run->settings;
    animrad_result result = ANIMRAD_OK;
    if (o->sequence_length > 0) {
        result = replay(run, all);
        free(all);
        return result;
    }
    while (result == ANIMRAD_OK) {
        if (o->max_shots && run->scene->stats.shots >= o->max_shots)
            break;
        if (o->tolerance > 0 && largest_relative_residual(s) <= o->tolerance)
            break;
        uint32_t best = next_shooter(run, UINT32_MAX);
        if (best == UINT32_MAX)
            break;
        shoot_patch(run, best, all, s->topology.frames);
        result = after_shot(run, best, UINT32_MAX,
                            o->max_shots ? (double)run->scene->stats.shots / (double)o->max_shots : 0);
    }
    free(all);
    return result;
}

animrad_result solve_per_frame(solve_run *run)
{
    solver *s = run->s;
    const solve_settings *o = &run->settings;
    animrad_result result = ANIMRAD_OK;
    for (uint32_t frame = 0; frame < s->topology.frames && result == ANIMRAD_OK; frame++) {
        uint64_t shots = 0;
        while (result == ANIMRAD_OK) {
            if (o->max_shots && shots >= o->max_shots)
                break;
            if (o->tolerance > 0 && s->state.relative[frame] <= o->tolerance)
                break;
            components_frame_weights(&s->components, &s->topology, frame);
            uint32_t best = next_shooter(run, frame);
            if (best == UINT32_MAX)
                break;
            shoot_patch(run, best, &frame, 1);
            shots++;
            double done = (frame + (o->max_shots ? (double)shots / (double)o->max_shots : 0)) / s->topology.frames;
            result = after_shot(run, best, frame, done);
        }
    }
    return result;
}
