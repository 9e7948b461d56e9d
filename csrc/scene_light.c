/*
 * Point, spot and sun lights and distant sets at the API boundary: every vector checked (finite,
 * in range, a nonzero direction), directions normalised, and the refusal naming the light.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "util.h"

typedef enum vector_kind { POSITION, DIRECTION, INTENSITY } vector_kind;

/* Validates count vec3s of a light: finite and in range; a direction nonzero, an intensity not
 * negative. Element i of a distant set is named by its frame and direction (per of them a frame). */
static animrad_result check_light_vectors(animrad_scene *scene, const char *name, const char *what, const float *v,
                                          size_t count, uint32_t per, vector_kind kind)
{
    float limit = kind == POSITION ? ANIMRAD_MAX_COORDINATE : kind == INTENSITY ? ANIMRAD_MAX_RADIANCE : FLT_MAX;
    if (!v) {
        animrad_set_error(scene, "light '%s': %s is NULL", name, what);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    for (size_t i = 0; i < count; i++) {
        const float *x = v + 3 * i;
        bool finite = isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2]);
        bool in_range = fabsf(x[0]) <= limit && fabsf(x[1]) <= limit && fabsf(x[2]) <= limit;
        bool negative = kind == INTENSITY && (x[0] < 0 || x[1] < 0 || x[2] < 0);
        if (!finite || !in_range || negative || (kind == DIRECTION && x[0] == 0 && x[1] == 0 && x[2] == 0)) {
            const char *why = !finite ? "not finite" : !in_range ? "out of range" : negative ? "negative" : "zero";
            if (per > 1)
                animrad_set_error(scene, "light '%s': %s %u in frame %u is %s", name, what,
                                  (uint32_t)(i % per), (uint32_t)(i / per), why);
            else
                animrad_set_error(scene, "light '%s': %s in frame %u is %s", name, what, (uint32_t)i, why);
            return ANIMRAD_ERROR_INVALID_ARGUMENT;
        }
    }
    return ANIMRAD_OK;
}

/* The checks of a light's type, falloff, vectors, intensity and cone. */
static animrad_result check_light(animrad_scene *scene, const char *name, const animrad_light_desc *desc)
{
    bool spot = desc->type == ANIMRAD_LIGHT_SPOT, set = desc->type == ANIMRAD_LIGHT_DISTANT_SET;
    if (desc->type != ANIMRAD_LIGHT_POINT && !spot && desc->type != ANIMRAD_LIGHT_SUN && !set) {
        animrad_set_error(scene, "light '%s': unknown type %d", name, (int)desc->type);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    if (set ? desc->direction_count < 1 || desc->direction_count > ANIMRAD_MAX_DIRECTIONS || desc->transform_per_frame
            : desc->direction_count != 0) {
        animrad_set_error(scene, "light '%s': direction_count %u %s", name, desc->direction_count,
                          !set ? "must be 0 for a light that is not a distant set"
                          : desc->transform_per_frame ? "with transform_per_frame: a distant set's directions are fixed"
                                                      : "is not in 1 .. ANIMRAD_MAX_DIRECTIONS");
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    uint32_t directions = animrad_light_directions(desc);
    size_t transforms = (desc->transform_per_frame ? scene->frame_count : 1) * (size_t)directions;
    size_t intensities = (desc->intensity_per_frame ? scene->frame_count : 1) * (size_t)directions;
    if (spot && desc->spot_falloff != ANIMRAD_SPOT_FALLOFF_NONE && desc->spot_falloff != ANIMRAD_SPOT_FALLOFF_COSINE) {
        animrad_set_error(scene, "light '%s': unknown spot_falloff %d (0 none, 1 cosine)", name,
                          (int)desc->spot_falloff);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    animrad_result result = ANIMRAD_OK;
    if (desc->type != ANIMRAD_LIGHT_SUN && !set)
        result = check_light_vectors(scene, name, "position", desc->position, transforms, 1, POSITION);
    if (result == ANIMRAD_OK && desc->type != ANIMRAD_LIGHT_POINT)
        result = check_light_vectors(scene, name, "direction", desc->direction, transforms, directions, DIRECTION);
    if (result == ANIMRAD_OK)
        result = check_light_vectors(scene, name, "intensity", desc->intensity, intensities, directions, INTENSITY);
    if (result == ANIMRAD_OK && spot &&
        (!(desc->spot_angle > 0 && desc->spot_angle <= 3.14159265f) ||
         !(desc->spot_blend >= 0 && desc->spot_blend <= 1))) {
        animrad_set_error(scene, "light '%s': spot angle %g must be in (0, pi] and blend %g in [0, 1]", name,
                          (double)desc->spot_angle, (double)desc->spot_blend);
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    return result;
}

/* Copies the light's arrays into l (directions normalised) and points l->desc at the copies. */
static animrad_result copy_light(animrad_scene *scene, light *l, const animrad_light_desc *desc)
{
    uint32_t directions = animrad_light_directions(desc);
    size_t transforms = (desc->transform_per_frame ? scene->frame_count : 1) * (size_t)directions;
    size_t intensities = (desc->intensity_per_frame ? scene->frame_count : 1) * (size_t)directions;
    animrad_result result = ANIMRAD_OK;
    void *copy;
    if (desc->type != ANIMRAD_LIGHT_SUN && desc->type != ANIMRAD_LIGHT_DISTANT_SET) {
        result = scene_copy_array(scene, l->name, desc->position, 3 * (size_t)transforms, sizeof(float), &copy);
        l->position = copy;
    }
    if (result == ANIMRAD_OK && desc->type != ANIMRAD_LIGHT_POINT) {
        result = scene_copy_array(scene, l->name, desc->direction, 3 * (size_t)transforms, sizeof(float), &copy);
        l->direction = copy;
        for (size_t i = 0; result == ANIMRAD_OK && i < transforms; i++) {
            float *d = l->direction + 3 * i;
            double length = sqrt((double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2]);
            for (int k = 0; k < 3; k++)
                d[k] = (float)(d[k] / length);
        }
    }
    if (result == ANIMRAD_OK) {
        result = scene_copy_array(scene, l->name, desc->intensity, 3 * (size_t)intensities, sizeof(float), &copy);
        l->intensity = copy;
    }
    if (result != ANIMRAD_OK)
        return result;
    l->desc = *desc;
    l->desc.name = l->name;
    l->desc.position = l->position;
    l->desc.direction = l->direction;
    l->desc.intensity = l->intensity;
    l->desc.transform_per_frame = desc->transform_per_frame != 0;
    l->desc.intensity_per_frame = desc->intensity_per_frame != 0;
    l->desc.casts_no_shadows = desc->casts_no_shadows != 0;
    return ANIMRAD_OK;
}

animrad_result animrad_scene_add_light(animrad_scene *scene, const animrad_light_desc *desc, uint32_t *out_light_index)
{
    light l;
    memset(&l, 0, sizeof l);
    animrad_result result = scene_begin_add(scene, desc != NULL, "light", "lights", desc ? desc->name : NULL,
                                            scene ? scene->light_count : 0, &l.name);
    if (result != ANIMRAD_OK)
        return result;
    result = check_light(scene, l.name, desc);
    if (result == ANIMRAD_OK)
        result = copy_light(scene, &l, desc);
    if (result == ANIMRAD_OK &&
        !scene_reserve((void **)&scene->lights, &scene->light_capacity, scene->light_count, sizeof *scene->lights)) {
        animrad_set_error(scene, "light '%s': out of memory", l.name);
        result = ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    if (result != ANIMRAD_OK) {
        scene_light_free(&l);
        return result;
    }
    if (out_light_index)
        *out_light_index = scene->light_count;
    scene->lights[scene->light_count++] = l;
    return ANIMRAD_OK;
}

animrad_result animrad_scene_get_light(const animrad_scene *scene, uint32_t light_index, animrad_light_desc *out_light)
{
    if (!scene || !out_light || light_index >= scene->light_count)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    *out_light = scene->lights[light_index].desc;
    return ANIMRAD_OK;
}
