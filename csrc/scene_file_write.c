/*
 * Writing scene files (docs/scene-format.md), built only on the public API: the scene is read
 * through animrad_scene_get_mesh/get_light, so a file can never hold something the API would not
 * accept. The file is replaced atomically (temporary file, rename).
 */
#define _POSIX_C_SOURCE 200809L

#include "scene_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util.h"

/* ---------------------------------------------------------------------------------------------
 * Writing
 * ------------------------------------------------------------------------------------------- */

typedef struct file_writer {
    animrad_scene *scene;
    FILE *file;
    const char *path; /* the temporary file, for messages */
} file_writer;

static animrad_result write_bytes(file_writer *w, const void *bytes, size_t size)
{
    if (fwrite(bytes, 1, size, w->file) == size)
        return ANIMRAD_OK;
    char reason[128];
    errno_text(errno, reason, sizeof reason);
    animrad_set_error(w->scene, "cannot write scene file '%s': %s", w->path, reason);
    return ANIMRAD_ERROR_IO;
}

static animrad_result write_u32(file_writer *w, uint32_t value)
{
    uint8_t bytes[4];
    encode_u32(bytes, value);
    return write_bytes(w, bytes, sizeof bytes);
}

static animrad_result write_u64(file_writer *w, uint64_t value)
{
    uint8_t bytes[8];
    encode_u32(bytes, (uint32_t)value);
    encode_u32(bytes + 4, (uint32_t)(value >> 32));
    return write_bytes(w, bytes, sizeof bytes);
}

/* An array of 4-byte elements (u32 or the bits of f32) preceded by its element count; NULL
 * writes the count 0. Encoded in chunks so the output is little-endian on every host. */
static animrad_result write_array32(file_writer *w, const void *elements, uint64_t count, int is_float)
{
    if (!elements)
        return write_u64(w, 0);
    animrad_result result = write_u64(w, count);
    uint8_t chunk[4096];
    const size_t chunk_elements = sizeof chunk / 4;
    for (uint64_t first = 0; result == ANIMRAD_OK && first < count; first += chunk_elements) {
        size_t n = count - first < chunk_elements ? (size_t)(count - first) : chunk_elements;
        for (size_t i = 0; i < n; i++) {
            uint32_t value = is_float ? float_bits(((const float *)elements)[first + i])
                                      : ((const uint32_t *)elements)[first + i];
            encode_u32(chunk + 4 * i, value);
        }
        result = write_bytes(w, chunk, 4 * n);
    }
    return result;
}

static animrad_result write_bytes_array(file_writer *w, const uint8_t *elements, uint64_t count)
{
    if (!elements)
        return write_u64(w, 0);
    animrad_result result = write_u64(w, count);
    return result != ANIMRAD_OK ? result : write_bytes(w, elements, (size_t)count);
}

/* A name as length + bytes; NULL and "" both write length 0 (read back as NULL). */
static animrad_result write_name(file_writer *w, const char *kind, uint32_t index, const char *name)
{
    size_t length = name ? strlen(name) : 0;
    if (length > SCENE_FILE_MAX_NAME) {
        animrad_set_error(w->scene, "%s %u: name of %zu bytes is longer than the scene file's limit of %u",
                          kind, index, length, SCENE_FILE_MAX_NAME);
        return ANIMRAD_ERROR_LIMIT;
    }
    animrad_result result = write_u32(w, (uint32_t)length);
    return result != ANIMRAD_OK || length == 0 ? result : write_bytes(w, name, length);
}


static animrad_result write_mesh(file_writer *w, uint32_t index, uint32_t frame_count)
{
    animrad_mesh_desc m;
    TRY(animrad_scene_get_mesh(w->scene, index, &m));
    uint32_t flags = (m.positions_per_frame ? MESH_POSITIONS_PER_FRAME : 0u) |
                     (m.reflectance_per_frame ? MESH_REFLECTANCE_PER_FRAME : 0u) |
                     (m.emission && m.emission_per_frame ? MESH_EMISSION_PER_FRAME : 0u) |
                     (m.casts_no_shadows ? MESH_CASTS_NO_SHADOWS : 0u) |
                     (m.shoots_unshadowed ? MESH_SHOOTS_UNSHADOWED : 0u);
    TRY(write_name(w, "mesh", index, m.name));
    TRY(write_u32(w, m.vertex_count));
    TRY(write_u32(w, m.triangle_count));
    TRY(write_u32(w, m.corner_count));
    TRY(write_u32(w, m.face_count));
    TRY(write_u32(w, flags));
    TRY(write_array32(w, m.triangle_vertices, 3ull * m.triangle_count, 0));
    TRY(write_array32(w, m.triangle_corners, 3ull * m.triangle_count, 0));
    TRY(write_array32(w, m.triangle_faces, m.triangle_count, 0));
    TRY(write_array32(w, m.positions, array_length(3, m.vertex_count, m.positions_per_frame, frame_count), 1));
    TRY(write_array32(w, m.corner_normals, array_length(3, m.corner_count, m.positions_per_frame, frame_count), 1));
    TRY(write_array32(w, m.reflectance, array_length(3, m.face_count, m.reflectance_per_frame, frame_count), 1));
    TRY(write_array32(w, m.emission, array_length(3, m.face_count, m.emission_per_frame, frame_count), 1));
    return write_bytes_array(w, m.presence, frame_count);
}

static animrad_result write_light(file_writer *w, uint32_t index, uint32_t frame_count)
{
    animrad_light_desc l;
    TRY(animrad_scene_get_light(w->scene, index, &l));
    uint32_t flags = (l.transform_per_frame ? LIGHT_TRANSFORM_PER_FRAME : 0u) |
                     (l.intensity_per_frame ? LIGHT_INTENSITY_PER_FRAME : 0u) |
                     (l.casts_no_shadows ? LIGHT_CASTS_NO_SHADOWS : 0u);
    bool set = l.type == ANIMRAD_LIGHT_DISTANT_SET;
    uint32_t directions = animrad_light_directions(&l);
    uint64_t transform_length = array_length(3, directions, l.transform_per_frame, frame_count);
    TRY(write_name(w, "light", index, l.name));
    uint32_t type = l.type == ANIMRAD_LIGHT_POINT ? FILE_LIGHT_POINT
                    : l.type == ANIMRAD_LIGHT_SUN ? FILE_LIGHT_SUN
                    : set ? FILE_LIGHT_DISTANT_SET
                    : l.spot_falloff == ANIMRAD_SPOT_FALLOFF_COSINE ? FILE_LIGHT_SPOT_COSINE
                                                                    : FILE_LIGHT_SPOT_FLAT;
    TRY(write_u32(w, type));
    TRY(write_u32(w, flags));
    TRY(write_u32(w, float_bits(l.spot_angle)));
    TRY(write_u32(w, float_bits(l.spot_blend)));
    if (set)
        TRY(write_u32(w, l.direction_count));
    TRY(write_array32(w, l.position, transform_length, 1));
    TRY(write_array32(w, l.direction, transform_length, 1));
    return write_array32(w, l.intensity, array_length(3, directions, l.intensity_per_frame, frame_count), 1);
}

static animrad_result write_scene(file_writer *w)
{
    uint32_t frame_count = animrad_scene_frame_count(w->scene);
    uint32_t mesh_count = animrad_scene_mesh_count(w->scene);
    uint32_t light_count = animrad_scene_light_count(w->scene);
    TRY(write_bytes(w, SCENE_FILE_MAGIC, sizeof SCENE_FILE_MAGIC));
    TRY(write_u32(w, SCENE_FILE_VERSION));
    TRY(write_u32(w, frame_count));
    TRY(write_u32(w, mesh_count));
    TRY(write_u32(w, light_count));
    for (uint32_t i = 0; i < mesh_count; i++)
        TRY(write_mesh(w, i, frame_count));
    for (uint32_t i = 0; i < light_count; i++)
        TRY(write_light(w, i, frame_count));
    return ANIMRAD_OK;
}

/* Makes the written bytes durable and closes the file; the file is closed whatever happens. */
static animrad_result finish_file(file_writer *w)
{
    int error = 0;
    if (fflush(w->file) != 0 || fsync(fileno(w->file)) != 0)
        error = errno;
    if (fclose(w->file) != 0 && error == 0)
        error = errno;
    w->file = NULL;
    if (error == 0)
        return ANIMRAD_OK;
    char reason[128];
    errno_text(error, reason, sizeof reason);
    animrad_set_error(w->scene, "cannot write scene file '%s': %s", w->path, reason);
    return ANIMRAD_ERROR_IO;
}

animrad_result animrad_scene_write_file(animrad_scene *scene, const char *path)
{
    if (!scene)
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    animrad_clear_error(scene);
    if (!path || !*path) {
        animrad_set_error(scene, "animrad_scene_write_file: path is NULL or empty");
        return ANIMRAD_ERROR_INVALID_ARGUMENT;
    }
    /* A temporary name of this process in the same directory, so rename() replaces the file
     * atomically and a crash never leaves a half-written scene under the real name. */
    size_t temp_capacity = strlen(path) + 32;
    char *temp_path = malloc(temp_capacity);
    if (!temp_path) {
        animrad_set_error(scene, "animrad_scene_write_file: out of memory");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    snprintf(temp_path, temp_capacity, "%s.tmp-%ld", path, (long)getpid());

    file_writer w = {scene, fopen(temp_path, "wb"), temp_path};
    animrad_result result;
    if (!w.file) {
        char reason[128];
        errno_text(errno, reason, sizeof reason);
        animrad_set_error(scene, "cannot create scene file '%s': %s", temp_path, reason);
        free(temp_path);
        return ANIMRAD_ERROR_IO;
    }
    result = write_scene(&w);
    if (result == ANIMRAD_OK)
        result = finish_file(&w);
    else
        fclose(w.file);
    if (result == ANIMRAD_OK && rename(temp_path, path) != 0) {
        char reason[128];
        errno_text(errno, reason, sizeof reason);
        animrad_set_error(scene, "cannot rename '%s' to '%s': %s", temp_path, path, reason);
        result = ANIMRAD_ERROR_IO;
    }
    if (result != ANIMRAD_OK)
        remove(temp_path);
    free(temp_path);
    return result;
}

