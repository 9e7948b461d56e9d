/*
 * animrad_solve (docs/ALGORITHM.md §5): checks the options, refuses a solve that cannot fit in
 * memory (§14), builds what is missing (topology once per scene, patches once per patch size),
 * starts the solve state from the scene's emission, shoots the lights, then runs a solve loop.
 * Also the solver's lifetime and the corner radiance the results are read from.
 */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "solver.h"
#include "util.h"

/* The caller's options and experimental options (either NULL: defaults) as one struct, once both
 * struct sizes are this library's. */
static animrad_result copy_settings(animrad_scene *scene, const animrad_options *options,
                                    const animrad_experimental_options *experimental, solve_settings *out)
{
    if (!animrad_options_size_ok(options)) {
        animrad_set_error(scene,
                          "options: struct_size is %u, this library's animrad_options has %zu bytes; initialise "
                          "the options with animrad_options_init()",
                          options->struct_size, sizeof *options);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (experimental && experimental->struct_size != sizeof *experimental) {
        animrad_set_error(scene,
                          "experimental options: struct_size is %u, this library's animrad_experimental_options "
                          "has %zu bytes; initialise them with animrad_experimental_options_init()",
                          experimental->struct_size, sizeof *experimental);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    animrad_options o;
    animrad_experimental_options x;
    animrad_options_init(&o);
    animrad_experimental_options_init(&x);
    if (options)
        o = *options;
    if (experimental)
        x = *experimental;
    *out = (solve_settings){.mode = o.mode, .max_shots = o.max_shots, .tolerance = o.tolerance,
                            .samples = o.samples, .threads = o.threads, .seed = o.seed,
                            .patch_faces = o.patch_faces, .opening = x.opening, .ambient = o.ambient != 0,
                            .overshoot = x.overshoot != 0, .whole_faces = x.whole_faces != 0,
                            .flat_patches = x.flat_patches != 0,
                            .link_budget = x.no_links ? 0
                                           : x.link_budget ? x.link_budget
                                                           : (uint64_t)(ANIMRAD_DEFAULT_LINK_SHARE *
                                                                        (double)animrad_memory_budget()),
                            .sequence = x.shooter_sequence, .sequence_length = x.shooter_sequence_length,
                            .progress = o.progress, .progress_user_data = o.progress_user_data,
                            .distribution = x.distribution};
    return ANIMRAD_OK;
}

static animrad_result check_settings(animrad_scene *scene, const solve_settings *o)
{
    if (o->mode != ANIMRAD_MODE_SIMULTANEOUS && o->mode != ANIMRAD_MODE_PER_FRAME) {
        animrad_set_error(scene, "options: unknown mode %d", (int)o->mode);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (!(o->tolerance >= 0) || !isfinite(o->tolerance)) {
        animrad_set_error(scene, "options: tolerance %g must be a finite number >= 0", o->tolerance);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (o->threads > ANIMRAD_MAX_THREADS) {
        animrad_set_error(scene, "options: %u threads is more than the maximum %u", o->threads, ANIMRAD_MAX_THREADS);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (o->patch_faces > ANIMRAD_MAX_PATCH_FACES) {
        animrad_set_error(scene, "options: %u faces per patch is more than the maximum %u", o->patch_faces,
                          ANIMRAD_MAX_PATCH_FACES);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (!(o->opening >= 0 && o->opening <= 1)) {
        animrad_set_error(scene, "experimental options: opening %g is not in [0, 1]", o->opening);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (o->samples > ANIMRAD_MAX_SAMPLES) {
        animrad_set_error(scene, "options: %u samples is more than the maximum %u", o->samples, ANIMRAD_MAX_SAMPLES);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    const animrad_distribution *d = o->distribution;
    if (d && (d->size == 0 || d->size > ANIMRAD_MAX_PROCESSES || d->rank >= d->size || !d->allgather ||
              !d->broadcast || !d->gather)) {
        animrad_set_error(scene,
                          "experimental options: distribution of rank %u in %u processes (at most %u) with %s "
                          "exchange functions",
                          d->rank, d->size, ANIMRAD_MAX_PROCESSES,
                          d->allgather && d->broadcast && d->gather ? "all" : "missing");
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (o->sequence_length > 0 && !o->sequence) {
        animrad_set_error(scene, "options: shooter_sequence is NULL but its length is %llu",
                          (unsigned long long)o->sequence_length);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    return ANIMRAD_OK;
}

/* Once the topology is built: every face of the sequence exists, in the scene's meshes or in the
 * split meshes after them (§9b), which are known only then. */
static animrad_result check_sequence(animrad_scene *scene, const solve_settings *settings, const topology *t)
{
    for (uint64_t i = 0; i < settings->sequence_length; i++) {
        uint32_t mesh_index = (uint32_t)(settings->sequence[i] >> 32), face = (uint32_t)settings->sequence[i];
        if (mesh_index >= t->mesh_count || face >= t->scene_meshes[mesh_index].desc.face_count) {
            animrad_set_error(scene, "options: shooter_sequence[%llu] names mesh %u face %u, which does not exist",
                              (unsigned long long)i, mesh_index, face);
            return ANIMRAD_ERROR_INVALID_ARGUMENT;
        }
    }
    return ANIMRAD_OK;
}

/* Zero values stand for the defaults (animrad.h). */
static void apply_defaults(solve_settings *settings)
{
    if (settings->samples == 0)
        settings->samples = ANIMRAD_DEFAULT_SAMPLES;
    if (settings->patch_faces == 0)
        settings->patch_faces = ANIMRAD_DEFAULT_PATCH_FACES;
    if (settings->opening == 0)
        settings->opening = ANIMRAD_DEFAULT_OPENING;
    if (settings->tolerance == 0 && settings->max_shots == 0 && settings->sequence_length == 0)
        settings->tolerance = ANIMRAD_DEFAULT_TOLERANCE;
}

/* The most directions of any distant set of the scene (1 without one): a receiver's rays of its shot. */
static size_t most_directions(const animrad_scene *scene)
{
    size_t most = 1;
    for (uint32_t i = 0; i < scene->light_count; i++)
        if (animrad_light_directions(&scene->lights[i].desc) > most)
            most = animrad_light_directions(&scene->lights[i].desc);
    return most;
}

static bool thread_state_init(thread_state *ts, const solver *s, size_t directions)
{
    bool ok = visibility_query_init(&ts->query, s->topology.frames) == ANIMRAD_OK;
    ts->single_frame = animrad_calloc(ts->query.mask_words, sizeof(uint64_t));
    size_t nodes = 2 * (size_t)(s->patches.max_faces ? s->patches.max_faces : 1);
    size_t rays = nodes * s->state.samples > directions ? nodes * s->state.samples : directions;
    ts->visible = animrad_calloc((nodes > directions ? nodes : directions) * s->topology.frames, sizeof(double));
    ts->weights = animrad_calloc(rays, sizeof(double));
    ts->ray_sample = animrad_calloc(nodes * s->state.samples, sizeof(uint32_t));
    ts->targets = animrad_calloc(3 * directions, sizeof(float));
    ts->polygon_scratch = animrad_calloc(9 * (size_t)(s->patches.max_loop_size ? s->patches.max_loop_size : 1),
                                         sizeof(double));
    ts->cut = animrad_calloc(nodes, sizeof *ts->cut);
    ts->cut_factor = animrad_calloc(nodes, sizeof *ts->cut_factor);
    ts->cut_weight = animrad_calloc(nodes, sizeof *ts->cut_weight);
    ts->cut_entries = animrad_calloc(nodes, sizeof *ts->cut_entries);
    ts->cut_pool = animrad_calloc(nodes * link_run_capacity(s->topology.frames), sizeof *ts->cut_pool);
    ts->cut_values = animrad_calloc(s->topology.frames, sizeof *ts->cut_values);
    ts->split_seen = animrad_calloc(s->topology.frames, sizeof *ts->split_seen);
    ts->split_frames = animrad_calloc(ts->query.mask_words, sizeof *ts->split_frames);
    return ok && ts->single_frame && ts->visible && ts->weights && ts->ray_sample && ts->targets &&
           ts->polygon_scratch && ts->cut && ts->cut_factor && ts->cut_weight && ts->cut_entries && ts->cut_pool &&
           ts->cut_values && ts->split_seen && ts->split_frames;
}

/* Adds a worker's counters to the statistics and frees its scratch. */
static void thread_state_finish(thread_state *ts, animrad_stats *stats, animrad_experimental_stats *experimental)
{
    stats->rays += ts->query.rays;
    stats->dynamic_rays += ts->query.dynamic_rays;
    experimental->filter_calls += ts->query.filter_calls;
    stats->form_factors += ts->form_factors;
    visibility_query_free(&ts->query);
    free(ts->single_frame);
    free(ts->visible);
    free(ts->weights);
    free(ts->targets);
    free(ts->polygon_scratch);
    free(ts->ray_sample);
    free(ts->cut);
    free(ts->cut_factor);
    free(ts->cut_weight);
    free(ts->cut_entries);
    free(ts->cut_pool);
    free(ts->cut_values);
    free(ts->split_seen);
    free(ts->split_frames);
    link_list_free(&ts->pending);
}

/* The solver of the scene with patches for this solve's size and a fresh state. */
static animrad_result prepare_solver(animrad_scene *scene, const animrad_options *options,
                                     const solve_settings *settings, uint32_t threads)
{
    if (scene->solver && scene->solver->topology.whole_faces != settings->whole_faces) {
        solver_destroy(scene->solver); /* its elements are other faces */
        scene->solver = NULL;
    }
    if (!scene->solver) {
        solver *s = calloc(1, sizeof *s);
        if (!s) {
            animrad_set_error(scene, "out of memory for the solver");
            return ANIMRAD_ERROR_OUT_OF_MEMORY;
        }
        animrad_result result =
            topology_build(&s->topology, scene, threads, settings->whole_faces, &scene->stats.seconds_bvh, scene->error, sizeof scene->error);
        if (result != ANIMRAD_OK) {
            free(s);
            return result;
        }
        for (uint32_t i = 0; i < scene->mesh_count; i++) {
            uint32_t end = i + 1 < s->topology.mesh_count ? s->topology.meshes[i + 1].first_receiver
                                                     : s->topology.receiver_count;
            scene->meshes[i].info.receiver_count = end - s->topology.meshes[i].first_receiver;
        }
        scene->solver = s;
        /* Again with the faces the topology split (§9b), before the state that grows with them. */
        result = animrad_check_memory(scene, options, settings->distribution);
        if (result != ANIMRAD_OK)
            return result;
    }
    solver *s = scene->solver;
    if (s->patches.limit != settings->patch_faces || s->patches.flat != settings->flat_patches) {
        patches_free(&s->patches);
        if (!patches_build(&s->patches, &s->topology, settings->patch_faces, settings->flat_patches)) {
            animrad_set_error(scene, "out of memory while grouping faces into patches");
            return ANIMRAD_ERROR_OUT_OF_MEMORY;
        }
    }
    work_share_free(&s->share);
    if (!work_share_build(&s->share, &s->topology, &s->patches, settings->distribution)) {
        work_share_free(&s->share);
        animrad_set_error(scene, "out of memory for this process's share of the solve");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    if (!solve_state_init(s, settings->samples, settings->seed, settings->ambient)) {
        solve_state_free(s);
        animrad_set_error(scene, "out of memory for the solver state");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    return ANIMRAD_OK;
}

/* The residuals of the emission, the lights shot into every frame, and the power after them that
 * the stopping rule measures against (§5, §11). */
static void shoot_lights(solve_run *run)
{
    solver *s = run->s;
    refresh_residuals(run);
    for (uint32_t i = 0; i < run->scene->light_count; i++)
        shoot_light(run, &run->scene->lights[i]);
    memcpy(s->state.initial, s->state.residual, s->topology.frames * sizeof *s->state.initial);
    for (size_t k = 0; k < (size_t)s->topology.mesh_count * s->topology.frames; k++)
        s->components.mesh_level[k] = s->components.mesh_initial[k] = s->components.mesh_unshot[PARTIAL_SUMS * k];
    components_update(&s->components, &s->topology, &s->state);
}

static animrad_result run_solve(solve_run *run)
{
    animrad_result result = ANIMRAD_OK;
    run->threads = animrad_calloc(run->thread_count, sizeof *run->threads);
    bool ok = run->threads != NULL;
    size_t directions = most_directions(run->scene);
    for (uint32_t t = 0; ok && t < run->thread_count; t++)
        ok = thread_state_init(&run->threads[t], run->s, directions);
    if (!ok) {
        animrad_set_error(run->scene, "out of memory for the worker threads");
        result = ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    uint64_t link_budget = run->settings.mode == ANIMRAD_MODE_SIMULTANEOUS ? run->settings.link_budget : 0;
    if (ok && !links_init(&run->s->links, run->s->patches.count, run->s->topology.frames, link_budget)) {
        animrad_set_error(run->scene, "out of memory for the links' index (one entry a patch)");
        result = ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    run->scene->stats.seconds_build = animrad_now_seconds() - run->start;
    if (result == ANIMRAD_OK) {
        shoot_lights(run);
        result = run->settings.mode == ANIMRAD_MODE_SIMULTANEOUS ? solve_simultaneous(run) : solve_per_frame(run);
    }
    animrad_stats *stats = &run->scene->stats;
    for (uint32_t t = 0; run->threads && t < run->thread_count; t++)
        thread_state_finish(&run->threads[t], stats, &run->scene->experimental_stats);
    work_share *w = &run->s->share;
    if (result == ANIMRAD_OK || result == ANIMRAD_ERROR_CANCELLED) {
        if (!work_share_gathered(w, &run->s->topology, &run->s->state)) {
            animrad_set_error(run->scene, "out of memory for the results on process 0");
            result = ANIMRAD_ERROR_OUT_OF_MEMORY;
        }
        uint64_t counters[COUNTERS] = {stats->rays, stats->dynamic_rays, stats->form_factors,
                                       run->scene->experimental_stats.filter_calls};
        run->scene->experimental_stats.largest_process_rays = work_share_counters(w, counters);
        stats->rays = counters[0];
        stats->dynamic_rays = counters[1];
        stats->form_factors = counters[2];
        run->scene->experimental_stats.filter_calls = counters[3];
    }
    run->scene->results_here = w->rank == 0;
    run->scene->experimental_stats.link_bytes = run->s->links.bytes;
    run->scene->experimental_stats.linked_shots = run->s->links.linked_shots;
    links_free(&run->s->links);
    work_share_free(w);
    free(run->threads);
    return result;
}

animrad_result animrad_solve(animrad_scene *scene, const animrad_options *options)
{
    return animrad_solve_experimental(scene, options, NULL);
}

animrad_result animrad_solve_experimental(animrad_scene *scene, const animrad_options *options,
                                          const animrad_experimental_options *experimental)
{
    if (!scene)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    animrad_clear_error(scene);
    scene->has_results = false; /* whatever happens now, results of an earlier solve are gone */
    solve_run run = {.scene = scene};
    animrad_result result = copy_settings(scene, options, experimental, &run.settings);
    if (result == ANIMRAD_OK)
        result = check_settings(scene, &run.settings);
    if (result != ANIMRAD_OK)
        return result;
    if (scene->mesh_count == 0) {
        animrad_set_error(scene, "the scene has no meshes");
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    apply_defaults(&run.settings);
    run.thread_count = run.settings.threads ? run.settings.threads : (uint32_t)omp_get_num_procs();
    result = animrad_check_memory(scene, options, run.settings.distribution);
    if (result != ANIMRAD_OK)
        return result;

    scene->solve_started = true;
    memset(&scene->stats, 0, sizeof scene->stats);
    memset(&scene->experimental_stats, 0, sizeof scene->experimental_stats);
    scene->history_count = 0;
    run.start = animrad_now_seconds();
    result = prepare_solver(scene, options, &run.settings, run.thread_count);
    if (result != ANIMRAD_OK)
        return result;
    run.s = scene->solver;
    result = check_sequence(scene, &run.settings, &run.s->topology);
    if (result != ANIMRAD_OK)
        return result;
    result = run_solve(&run);

    animrad_stats *stats = &scene->stats;
    const solver *s = run.s;
    stats->residual = largest_relative_residual(s);
    stats->seconds_total = animrad_now_seconds() - run.start;
    stats->frames = s->topology.frames;
    stats->receivers = s->topology.receiver_count;
    stats->faces = s->topology.face_count;
    stats->threads = run.thread_count;
    stats->cancelled = result == ANIMRAD_ERROR_CANCELLED;
    scene->has_results = result == ANIMRAD_OK || result == ANIMRAD_ERROR_CANCELLED;
    return result;
}

void solver_destroy(solver *s)
{
    if (!s)
        return;
    solve_state_free(s);
    work_share_free(&s->share);
    patches_free(&s->patches);
    topology_free(&s->topology);
    free(s);
}

void solver_corner_light(const solver *s, uint32_t mesh_index, uint32_t frame, bool incoming, float *out_rgb)
{
    const topology *t = &s->topology;
    const mesh *m = &t->scene_meshes[mesh_index];
    const mesh_solver *ms = &t->meshes[mesh_index];
    bool present = mesh_present(m, frame);
    const float *rho_all = mesh_reflectance(m, frame), *emission_all = mesh_emission(m, frame);
    double ambient[3] = {0, 0, 0};
    if (s->state.ambient)
        for (int c = 0; c < 3; c++)
            ambient[c] = ambient_term(&s->components, t->frames, mesh_index, frame, c);
    for (uint32_t corner = 0; corner < m->desc.corner_count; corner++) {
        float *out = out_rgb + 3 * (size_t)corner;
        uint32_t face = ms->corner_face[corner];
        if (!present || face == UINT32_MAX) {
            out[0] = out[1] = out[2] = 0;
            continue;
        }
        uint32_t r = ms->corner_receiver[corner];
        size_t row = r == ANIMRAD_NO_RECEIVER ? 0 : s->state.result_row ? s->state.result_row[r] : r;
        const double *g = r != ANIMRAD_NO_RECEIVER ? s->state.gathered + (row * t->frames + frame) * 3 : NULL;
        for (int c = 0; c < 3; c++) {
            double emitted = emission_all ? emission_all[3 * (size_t)face + c] : 0;
            double gathered = (g ? g[c] : 0) + ambient[c];
            out[c] = (float)(incoming ? gathered : emitted + rho_all[3 * (size_t)face + c] * gathered);
        }
    }
}
