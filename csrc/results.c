/*
 * Results and statistics of the last solve: per-corner radiance and incoming light, counters and
 * the shot history.
 * Radiance is kept per receiver (gathered) and per face (emission, reflectance) and only turned
 * into per-corner values here, when the caller asks for one mesh and one frame.
 */
#include <string.h>

#include "internal.h"
#include "util.h"

/* Common checks of every result query. */
static animrad_result check_results(animrad_scene *scene)
{
    if (!scene)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    if (!scene->has_results) {
        animrad_set_error(scene, "no results: animrad_solve has not completed on this scene");
        return ANIMRAD_ERROR_STATE;
    }
    return ANIMRAD_OK;
}

/* A per-corner query: checks results, mesh, frame and the output's size, then writes the corners'
 * outgoing radiance or, with incoming, their incoming light. */
static animrad_result corner_query(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, bool incoming,
                                   float *out_rgb, size_t out_count)
{
    animrad_result result = check_results(scene);
    if (result != ANIMRAD_OK)
        return result;
    if (mesh_index >= scene->mesh_count) {
        animrad_set_error(scene, "mesh index %u out of range (%u meshes)", mesh_index, scene->mesh_count);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (frame >= scene->frame_count) {
        animrad_set_error(scene, "frame %u out of range (%u frames)", frame, scene->frame_count);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    size_t needed = (size_t)scene->meshes[mesh_index].desc.corner_count * 3;
    if (!out_rgb || out_count < needed) {
        animrad_set_error(scene, "mesh '%s': the output needs %zu floats, %zu given",
                          scene->meshes[mesh_index].name, needed, out_rgb ? out_count : 0);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (!scene->results_here) {
        animrad_set_error(scene, "the results of a solve shared by several processes are on process 0");
        return ANIMRAD_ERROR_STATE;
    }
    animrad_clear_error(scene);
    solver_corner_light(scene->solver, mesh_index, frame, incoming, out_rgb);
    return ANIMRAD_OK;
}

animrad_result animrad_get_corner_radiance(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, float *out_rgb,
                                           size_t out_count)
{
    return corner_query(scene, mesh_index, frame, false, out_rgb, out_count);
}

animrad_result animrad_get_corner_incoming(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, float *out_rgb,
                                           size_t out_count)
{
    return corner_query(scene, mesh_index, frame, true, out_rgb, out_count);
}

/* Copies a struct of the last solve (size bytes, from) to a caller's out, whose first field, a
 * uint32_t struct_size, the caller set to size: the layout it was compiled against. */
static animrad_result copy_sized(animrad_scene *scene, const char *name, void *out, const void *from, uint32_t size)
{
    if (!out) {
        if (scene)
            animrad_set_error(scene, "%s: the output is NULL", name);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    uint32_t struct_size;
    memcpy(&struct_size, out, sizeof struct_size);
    if (struct_size != size) {
        if (scene)
            animrad_set_error(scene, "%s: struct_size is %u, this library's struct has %u bytes", name, struct_size,
                              size);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    animrad_result result = check_results(scene);
    if (result == ANIMRAD_OK) {
        memcpy(out, from, size);
        memcpy(out, &size, sizeof size); /* the solver's copy leaves struct_size 0 */
    }
    return result;
}

animrad_result animrad_get_stats(animrad_scene *scene, animrad_stats *out_stats)
{
    return copy_sized(scene, "animrad_get_stats", out_stats, scene ? &scene->stats : NULL, sizeof *out_stats);
}

animrad_result animrad_get_experimental_stats(animrad_scene *scene, animrad_experimental_stats *out_stats)
{
    return copy_sized(scene, "animrad_get_experimental_stats", out_stats, scene ? &scene->experimental_stats : NULL,
                      sizeof *out_stats);
}

animrad_result animrad_get_history(animrad_scene *scene, animrad_shot_record *out_records, size_t capacity,
                                   size_t *out_count)
{
    if (!out_count || (capacity > 0 && !out_records))
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    animrad_result result = check_results(scene);
    if (result != ANIMRAD_OK)
        return result;
    size_t copied = capacity < scene->history_count ? capacity : scene->history_count;
    if (copied)
        memcpy(out_records, scene->history, copied * sizeof *out_records);
    *out_count = scene->history_count;
    return ANIMRAD_OK;
}
